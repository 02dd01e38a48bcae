#include "reproductions/reproduction.hpp"

#include "experiments/experiment_file.hpp"
#include "experiments/spec.hpp"

namespace hexshape::reproductions {

const std::vector<Reproduction>& reproductions() {
  static const std::vector<Reproduction> list = {
      {"section5", "Section 5: the uniform and the perturbed unit-cube grid", reproduce_section5},
      {"table4", "Table IV: CPU time against mesh size", reproduce_table4},
      {"table3", "Table III: an unstructured mesh with a few bad elements", reproduce_table3},
  };
  return list;
}

experiments::ExperimentResult run_spec(const nlohmann::json& spec_json, const ReproduceOptions& options,
                                       bool keep_meshes) {
  const experiments::ExperimentSpec spec = experiments::parse_experiment(spec_json, {}, "reproduction");
  experiments::RunnerOptions runner;
  if (!options.out_dir.empty()) runner.out_dir = options.out_dir / spec.name;
  runner.threads = options.threads;
  runner.quiet = options.quiet;
  runner.interrupt = options.interrupt;
  runner.keep_meshes = keep_meshes;
  return experiments::run_and_record(spec, runner);
}

void truncate_sweep(nlohmann::json& spec, std::size_t count) {
  if (!spec.contains("sweep")) return;
  nlohmann::json& sweep = spec["sweep"];
  if (sweep.is_array()) {
    if (sweep.size() > count) sweep.erase(sweep.begin() + static_cast<long>(count), sweep.end());
  } else if (sweep.contains("values")) {
    nlohmann::json& v = sweep["values"];
    if (v.size() > count) v.erase(v.begin() + static_cast<long>(count), v.end());
  }
}

double worst_before(const experiments::RunRecord& r) { return r.result.before.condition.max; }
double worst_after(const experiments::RunRecord& r) { return r.result.after.condition.max; }

std::string output_link(const ReproduceOptions& options, const nlohmann::json& spec, const std::string& file) {
  if (options.out_dir.empty()) return "";
  return spec.value("name", std::string("reproduction")) + "/" + file;
}

}  // namespace hexshape::reproductions
