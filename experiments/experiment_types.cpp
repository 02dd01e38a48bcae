#include "experiments/experiment_types.hpp"

#include "experiments/runner.hpp"
#include "experiments/spec.hpp"

#include <map>
#include <mutex>
#include <stdexcept>

namespace hexshape::experiments {
namespace {

Json run_optimize(const Json& raw, const ExperimentContext& context) {
  const ExperimentSpec spec = parse_experiment(raw, context.spec_dir, raw.value("name", std::string("experiment")));
  RunnerOptions options;
  options.out_dir = context.out_dir;
  options.threads = context.threads;
  options.quiet = context.quiet;
  options.interrupt = context.interrupt;
  options.checkpoint = context.checkpoint;
  const ExperimentResult result = run_experiment(spec, options);
  return result_to_json(spec, result);
}

struct Table {
  std::mutex mutex;
  std::map<std::string, ExperimentType> types{
      {"optimize",
       {"optimize meshes over a sweep of settings (experiments/README.md)",
        [](const Json& spec, const std::filesystem::path& dir) { parse_experiment(spec, dir); }, run_optimize}},
      // "level-set" and "convexity" (experiments/level_sets.*, experiments/convexity.*) go here.
  };
};

Table& table() {
  static Table t;
  return t;
}

}  // namespace

const ExperimentType* find_experiment_type(const std::string& name) {
  Table& t = table();
  std::lock_guard lock(t.mutex);
  const auto it = t.types.find(name);
  return it == t.types.end() ? nullptr : &it->second;
}

void register_experiment_type(const std::string& name, ExperimentType type) {
  Table& t = table();
  std::lock_guard lock(t.mutex);
  if (!t.types.emplace(name, std::move(type)).second)
    throw std::invalid_argument("experiment type '" + name + "' is already registered");
}

std::vector<std::string> experiment_type_names() {
  Table& t = table();
  std::lock_guard lock(t.mutex);
  std::vector<std::string> names;
  for (const auto& [n, _] : t.types) names.push_back(n);
  return names;
}

}  // namespace hexshape::experiments
