#include "experiments/experiment_types.hpp"

#include "experiments/convexity.hpp"
#include "experiments/level_sets.hpp"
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

// The studies write their own JSON/CSV files beside results.json (the plot scripts read them).
template <class Write>
Json run_and_write(Json result, const ExperimentContext& context, Write write) {
  if (!context.out_dir.empty()) write(result, context.out_dir);
  return result;
}

struct Table {
  std::mutex mutex;
  std::map<std::string, ExperimentType> types{
      {"optimize",
       {"optimize meshes over a sweep of settings (experiments/README.md)",
        [](const Json& spec, const std::filesystem::path& dir) { parse_experiment(spec, dir); }, run_optimize}},
      {"level-set",
       {"F on a grid of positions of one free node of a quad patch (paper Figs. 2-3; level_sets.hpp)",
        [](const Json& spec, const std::filesystem::path&) { parse_level_set_spec(spec); },
        [](const Json& spec, const ExperimentContext& context) {
          return run_and_write(run_level_set(parse_level_set_spec(spec)), context, write_level_set);
        }}},
      {"convexity",
       {"are the sublevel sets of F convex? random patches, one or two free nodes (convexity.hpp)",
        [](const Json& spec, const std::filesystem::path&) { parse_convexity_spec(spec); },
        [](const Json& spec, const ExperimentContext& context) {
          return run_and_write(run_convexity(parse_convexity_spec(spec)), context, write_convexity);
        }}},
      {"segment",
       {"F along one segment of one patch (a saved convexity counterexample; convexity.hpp)",
        [](const Json& spec, const std::filesystem::path&) { parse_segment_spec(spec); },
        [](const Json& spec, const ExperimentContext& context) {
          return run_and_write(run_segment(parse_segment_spec(spec)), context, write_segment);
        }}},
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
