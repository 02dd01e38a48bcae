#include "experiments/experiment_file.hpp"
#include "experiments/spec.hpp"
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"

#include <stdexcept>

namespace hexshape::reproductions {

using nlohmann::json;

void merge_patch(json& target, const json& patch, const std::string& where) {
  if (!patch.is_object()) {
    target = patch;
    return;
  }
  if (target.is_array()) {
    for (const auto& [key, value] : patch.items()) {
      if (key.empty() || key.find_first_not_of("0123456789") != std::string::npos || std::stoul(key) >= target.size())
        throw std::logic_error(where + ": '" + key + "' is not an index of the array it patches");
      merge_patch(target[std::stoul(key)], value, where + "." + key);
    }
    return;
  }
  if (!target.is_object()) target = json::object();
  for (const auto& [key, value] : patch.items()) {
    if (value.is_null()) target.erase(key);
    else merge_patch(target[key], value, where + "." + key);
  }
}

Experiments::Experiments(const std::string& id, const ReproduceOptions& options)
    : where_("reproductions/" + id + "/experiments.json"), options_(options), manifest_(embedded_json(where_)) {
  settings_ = manifest_.value("settings", json::object());
  if (settings_.contains("quick")) {
    const json patch = settings_["quick"];
    settings_.erase("quick");
    if (options_.quick) merge_patch(settings_, patch, where_ + ": settings.quick");
  }
}

const json& Experiments::entry(const std::string& key) const {
  if (!manifest_["experiments"].contains(key)) throw std::logic_error(where_ + ": experiments: no '" + key + "'");
  return manifest_["experiments"][key];
}

bool Experiments::runs(const std::string& key) const {
  const json& e = entry(key);
  if (!e.contains("modes")) return true;
  const std::string mode = options_.quick ? "quick" : "full";
  for (const auto& m : e["modes"])
    if (m == mode) return true;
  return false;
}

json Experiments::spec(const std::string& key) const {
  const json& e = entry(key);
  json spec = experiment_file(e["file"].get<std::string>());
  if (options_.quick && e.contains("quick")) merge_patch(spec, e["quick"], where_ + ": experiments." + key + ".quick");
  return spec;
}

experiments::ExperimentResult Experiments::run(const std::string& key) { return run(key, spec(key)); }

experiments::ExperimentResult Experiments::run(const std::string& key, const json& spec_json) {
  const experiments::ExperimentSpec spec = experiments::parse_experiment(spec_json, {}, "reproduction");
  experiments::RunContext runner;
  if (!options_.out_dir.empty()) runner.out_dir = options_.out_dir / spec.name;
  runner.threads = options_.threads;
  runner.quiet = options_.quiet;
  runner.interrupt = options_.interrupt;
  runner.keep_meshes = entry(key).value("keep_meshes", false);
  experiments::ExperimentResult result = experiments::run_and_record(spec, runner);
  for (const auto& r : result.runs) interrupted_ = interrupted_ || r.interrupted;
  return result;
}

json Experiments::run_study(const std::string& key) {
  const experiments::ExperimentSpec parsed = experiments::parse_experiment(spec(key), {}, "reproduction");
  experiments::RunContext context;
  if (!options_.out_dir.empty()) context.out_dir = options_.out_dir / parsed.name;
  context.threads = options_.threads;
  context.quiet = options_.quiet;
  context.interrupt = options_.interrupt;
  const experiments::RunOutcome outcome = experiments::record_experiment(parsed, context);
  const json& result = outcome.results["result"];
  interrupted_ = interrupted_ || outcome.status == "interrupted";
  return result;
}

std::string Experiments::output_link(const json& spec, const std::string& file) const {
  if (options_.out_dir.empty()) return "";
  return spec.value("name", std::string("reproduction")) + "/" + file;
}

}  // namespace hexshape::reproductions
