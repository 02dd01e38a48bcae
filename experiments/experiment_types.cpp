#include "experiments/experiment_types.hpp"

#include "experiments/convexity.hpp"
#include "experiments/level_sets.hpp"
#include "experiments/mesh_study.hpp"
#include "experiments/runner.hpp"

#include <any>

namespace hexshape::experiments {
namespace {

Json run_optimize(const ExperimentSpec& spec, const RunContext& context) {
  return result_to_json(spec, run_experiment(spec, context));
}

// A study: parsed once into its typed spec (kept in ExperimentSpec::study), run from it, its own
// JSON/CSV files written beside results.json (the plot scripts read them) and listed in the
// result's "files".
template <class Spec, class Run, class Write>
ExperimentType study(Spec (*parse)(const Json&), Run run, Write write) {
  return {[parse](ExperimentSpec& spec) { spec.study = parse(spec.raw); },
          [run, write](const ExperimentSpec& spec, const RunContext& context) {
            Json result = run(std::any_cast<const Spec&>(spec.study));
            if (context.out_dir.empty()) return result;
            Json files = Json::array();
            for (const auto& path : write(result, context.out_dir)) files.push_back(path.filename().string());
            result["files"] = std::move(files);
            return result;
          }};
}

}  // namespace

Registry<ExperimentType>& experiment_types() {
  static Registry<ExperimentType> registry(
      "experiment type",
      {{"optimize", "optimize meshes over a sweep of settings, with repetitions (the default type)",
        {parse_optimize, run_optimize}},
       {"level-set", "F on a grid of positions of one free node of a quad patch (paper Figs. 2-3)",
        study(parse_level_set_spec, [](const LevelSetSpec& s) { return run_level_set(s); }, write_level_set)},
       {"convexity", "are the sublevel sets of F convex? random patches, one or two free nodes",
        study(parse_convexity_spec, [](const ConvexitySpec& s) { return run_convexity(s); }, write_convexity)},
       {"segment", "F along one segment of one patch (re-runs a saved convexity counterexample)",
        study(parse_segment_spec, [](const SegmentSpec& s) { return run_segment(s); }, write_segment)},
       {"mesh-study", "mesh files x optimizers x boundary modes x metrics, each beside its published result",
        {[](ExperimentSpec& spec) { spec.study = parse_mesh_study(spec.raw, spec.base_dir, spec.name); },
         [](const ExperimentSpec& spec, const RunContext& context) {
           return run_mesh_study(std::any_cast<const MeshStudySpec&>(spec.study), context);
         }}}});
  return registry;
}

}  // namespace hexshape::experiments
