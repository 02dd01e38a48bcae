#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/distributed.hpp"
#include "cli/help_lists.hpp"
#include "cli/interrupt.hpp"
#include "cli/mesh_input.hpp"
#include "mesh/error.hpp"
#include "mesh/mesh_file.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace hexshape::cli {
namespace {

// The input is tangled and the untangling stage could not untangle it (with the boundary and
// fixed nodes where they are), or ran out of time.

void print_boundary(const optimizers::OptimizeResult& r) {
  if (!r.boundary) return;
  const auto& b = *r.boundary;
  std::fprintf(stderr,
               "  boundary slid: %d nodes on %d patches and %d feature curves, %d corners kept (feature angle %g)\n"
               "  boundary deviation: max %.4f%%, mean %.4f%% of the bounding-box diagonal\n",
               b.sliding_nodes, b.patches, b.curves, b.corners, b.feature_angle, 100.0 * b.deviation.max,
               100.0 * b.deviation.mean);
}

void print_no_harm(const optimizers::OptimizeResult& r) {
  if (r.no_harm && r.no_harm->applied) std::fprintf(stderr, "  %s\n", r.no_harm->reason.c_str());
}

}  // namespace

void print_summary(const optimizers::OptimizeResult& r, const std::string& output) {
  const auto& s = r.summary;
  if (r.untangle && r.untangle->before.tangled_cells > 0) {
    const auto& u = *r.untangle;
    std::fprintf(stderr, "untangle (%s): %s, tangled %d -> %d, %d iterations, %.3f s\n", u.method.c_str(),
                 optimizers::outcome(u).c_str(), u.before.tangled_cells, u.after.tangled_cells, u.summary.iterations,
                 u.summary.wall_seconds);
  }
  if (!r.shape_stage) {
    // The run ended with the untangling stage: no shape optimization to report.
    std::fprintf(stderr, "  worst-corner condition %.4f -> %.4f, min scaled Jacobian %.4f -> %.4f, tangled %d -> %d\n",
                 r.before.condition.max, r.after.condition.max, r.before.scaled_jacobian.min,
                 r.after.scaled_jacobian.min, r.before.tangled, r.after.tangled);
    print_boundary(r);
    if (!output.empty()) std::fprintf(stderr, "  wrote %s\n", output.c_str());
    return;
  }
  std::fprintf(stderr,
               "%s: %s (%s)\n  %d iterations, %ld evaluations (%ld with gradient), %.3f s wall, %.3f s CPU\n"
               "  culled: %d cells in the objective, %d free nodes\n"
               "  worst-corner condition %.4f -> %.4f, mean %.4f -> %.4f\n"
               "  min scaled Jacobian    %.4f -> %.4f, tangled %d -> %d\n",
               s.optimizer.c_str(), optimizers::to_string(s.status).c_str(), s.reason.c_str(), s.iterations,
               s.evaluations, s.gradient_evaluations, s.wall_seconds, s.cpu_seconds, r.active_cells, r.free_nodes,
               r.before.condition.max, r.after.condition.max, r.before.condition.mean, r.after.condition.mean,
               r.before.scaled_jacobian.min, r.after.scaled_jacobian.min, r.before.tangled, r.after.tangled);
  print_boundary(r);
  if (r.target_matrix == metrics::TargetKind::kInitial)
    std::fprintf(stderr, "  target: initial (each corner against its cell's starting shape; figures above against the ideal)\n");
  print_no_harm(r);
  if (!output.empty()) std::fprintf(stderr, "  wrote %s\n", output.c_str());
}

template <int K>
void write_optimized(const mesh::CellMesh<K>& m, const optimizers::OptimizeResult& result, const std::string& output) {
  mesh::WriteOptions write;
  // Assessed once, in optimize; a distributed run's result holds no whole-mesh cells.
  const bool assessed = result.after_cells.size() == m.cells.size();
  write.cell_fields = metrics::quality_fields(assessed ? result.after_cells : metrics::cell_qualities(m));
  if (result.boundary) write.point_fields.push_back({"boundary_distance", result.boundary->deviation.node_distance, 1});
  mesh::write_mesh(output, m, write);
}
template void write_optimized(const mesh::CellMesh<8>&, const optimizers::OptimizeResult&, const std::string&);
template void write_optimized(const mesh::CellMesh<4>&, const optimizers::OptimizeResult&, const std::string&);

namespace {

template <int K>
optimizers::OptimizeResult run(mesh::CellMesh<K>& m, const optimizers::OptimizeRequest& request,
                               const std::string& output, bool write_partial, bool& wrote) {
  optimizers::OptimizeResult result = optimizers::optimize(m, request);
  wrote = !result.untangle_failed() || write_partial;
  if (wrote) write_optimized(m, result, output);
  return result;
}

}  // namespace

int command_optimize(const Args& argv) {
  std::string input, output, kind = "auto", trace, settings_text, measure = "worst", gradient = "analytic";
  std::string untangle = "auto", untangle_method = "auto", untangle_settings, fixed_nodeset, boundary = "fixed", target = "ideal";
  optimizers::OptimizeRequest request;
  std::string preset_name = "fast", optimizer;
  double floor = -1.0;
  double target_budget = -1.0;
  bool json = false, quiet = false, no_cull = false, cull = false, in_place = false, to_convergence = false,
       write_partial = false, paper = false, allow_worse = false, no_sj_polish = false;
  Arguments args("optimize", "IN OUT [options]",
                 "Improves the shape of a hex (or quad) mesh by moving its interior nodes; boundary nodes and\n"
                 "nodes flagged `fixed` stay. A tangled input is untangled first (like CUBIT), unless\n"
                 "--untangle never. Writes OUT in the format of its extension with per-cell quality arrays,\n"
                 "through a temporary file, so OUT is never left half-written. Progress goes to stderr, a\n"
                 "summary at the end (or one JSON object with --json). Ctrl-C stops at the next iteration and\n"
                 "writes the best mesh reached (exit 130; during untangling there is none yet, so only with\n"
                 "--write-partial). Exit 4: the input could not be untangled with its boundary and fixed nodes\n"
                 "where they are (nothing written unless --write-partial).\n\n"
                 "A preset (optimizers/presets.hpp, the table experiment files use too) sets the optimizer,\n"
                 "floor, culling and gradient; every option below overrides what it sets. fast, the default,\n"
                 "brings the worst element below P where the paper's method stalls; for the paper's\n"
                 "finite-difference gradient add --gradient numerical to paper." +
                     help_section("Presets (--preset)", presets_help()) +
                     help_section("Metrics (--metric)", metrics_help()) +
                     help_section("Optimizers (--optimizer)", optimizers_help()) +
                     help_section("File formats (IN, OUT)", file_formats_help()));
  args.positional("IN", "input mesh (a format below)", &input);
  args.positional("OUT", "output mesh (a format below)", &output);
  args.option("--metric", "NAME", "shape metric (default condition; the list above)", &request.metric);
  args.option("--preset", "NAME", "starting configuration: " + preset_names_help() + " (default fast)", &preset_name);
  args.flag("--paper", "synonym for --preset paper", &paper);
  args.option("--optimizer", "NAME", "instead of the preset's optimizer (the list above)", &optimizer);
  args.option("--p", "P", "target: stop when the worst element condition (kappa/n) is below P (default 2)",
              &request.problem.p);
  args.option("--floor", "F", "floor on the metric's corner distortion (default: the preset's)", &floor);
  args.option("--measure", "worst|rms", "element condition driving P, floor and culling (default worst corner)",
              &measure);
  args.flag("--cull", "cull: move only the nodes of elements at or above P (default: the preset's)", &cull);
  args.flag("--no-cull", "optimize over all elements", &no_cull);
  args.flag("--converge", "ignore P as a stopping test and run to the optimizer's own convergence", &to_convergence);
  args.option("--target-budget", "N",
              "past P, go on converging while evaluations x active cells stay below N cell-evaluations\n"
              "(default: the preset's: fast 250000, so small meshes converge; paper 0: stop at P)",
              &target_budget);
  args.option("--gradient", "analytic|numerical", "gradient (default: the preset's): analytic or finite differences (the paper's)",
              &gradient);
  args.option("--time-limit", "SECONDS", "stop after this much wall time (the paper's q), untangling included",
              &request.options.time_limit);
  args.option("--max-iterations", "N", "stop after N iterations", &request.options.max_iterations);
  args.option("--threads", "N", "threads for element loops (default: all)", &request.problem.threads);
  args.option("--settings", "JSON", "optimizer-specific settings as a JSON object", &settings_text);
  args.option("--untangle", "auto|always|never", "untangle first: when tangled (default), always, or never", &untangle);
  args.option("--untangle-method", "auto|knupp|regularized",
              "untangling method (default auto: regularized, then knupp if it stalls)", &untangle_method);
  args.option("--untangle-settings", "JSON", "untangling settings as a JSON object (see optimizers/untangle.hpp)",
              &untangle_settings);
  args.flag("--write-partial", "when untangling fails, still write the best (tangled) mesh reached", &write_partial);
  args.option("--boundary", "fixed|slide",
              "fixed (default): boundary nodes never move; slide: they move on the input's boundary surface,\n"
              "feature curves and corners kept, in untangling too (hex meshes; the deviation is reported)",
              &boundary);
  args.option("--target", "ideal|initial",
              "the corners' target shapes: ideal (default): a cube corner; initial: each cell's own shape at\n"
              "the start (a stretched boundary layer stays stretched, its distortion is removed)",
              &target);
  args.flag("--allow-worse",
            "return the optimizer's result even when its min scaled Jacobian is lower or its worst condition\n"
            "higher than the input's (fast does no harm by default: the move is cut back until neither is worse)",
            &allow_worse);
  args.flag("--no-sj-polish",
            "skip the scaled-Jacobian polish after the shape stage (the fast preset's; optimizers/sj_polish.hpp)",
            &no_sj_polish);
  args.option("--feature-angle", "DEGREES",
              "with --boundary slide: a boundary edge whose faces meet at more than this is a feature (default 35)",
              &request.feature_angle);
  args.option("--surface-tolerance", "FRACTION",
              "with --boundary slide: the polish may lift a sliding node this far off the surface (a fraction of\n"
              "the bounding-box diagonal) where no move on it raises the smallest scaled Jacobian around it,\n"
              "and move a corner node in space within it (default 0.01; 0 keeps the boundary on the surface\n"
              "and the corners where they are)",
              &request.surface_tolerance);
  args.option("--max-boundary-displacement", "FRACTION",
              "with --boundary slide: after the polish, boundary nodes farther than this from where they started\n"
              "(a fraction of the diagonal) are pulled back as far as min SJ and worst condition allow (default\n"
              "0.025; 0: no pull)",
              &request.max_boundary_displacement);
  args.option("--max-surface-deviation", "FRACTION",
              "with --boundary slide: the polish keeps the two-sided distance between the result's boundary and\n"
              "the input's surface (the reported Hausdorff distance, a fraction of the diagonal) within this, or\n"
              "within what the shape stage left where that is more (default: the --surface-tolerance)",
              &request.max_surface_deviation);
  args.option("--trace", "FILE.csv", "write the per-iteration trace (the paper's Table III columns)", &trace);
  args.option("--kind", "auto|hex|quad", "which cells to read (auto: hexes when there are any)", &kind);
  args.option("--fixed-nodeset", "NAME", "also fix the nodes of this node set (Exodus node set, gmsh physical group)",
              &fixed_nodeset);
  args.flag("--json", "print one JSON object with status, iterations, evaluations, seconds, before, after", &json);
  args.flag("--quiet", "no progress on stderr", &quiet);
  args.flag("--in-place", "allow OUT to be the same file as IN", &in_place);
  if (!args.parse(argv)) return kExitOk;

  std::error_code ec;
  if (!in_place && std::filesystem::exists(output, ec) && std::filesystem::equivalent(input, output, ec))
    throw UsageError("optimize: OUT is the input file; pass --in-place to overwrite it");
  if (cull && no_cull) throw UsageError("optimize: --cull and --no-cull contradict each other");
  if (paper) {
    if (args.given("--preset") && preset_name != "paper")
      throw UsageError("optimize: --paper and --preset " + preset_name + " contradict each other");
    preset_name = "paper";
  }
  const auto preset = optimizers::presets().find(preset_name);
  if (!preset) throw UsageError("--preset: unknown preset '" + preset_name + "' (known: " + preset_names_help() + ")");
  // The preset sets optimizer, floor, culling and gradient; each option given overrides it.
  optimizers::apply(preset->value, request);
  if (!optimizer.empty()) request.optimizer = optimizer;
  if (allow_worse) request.do_no_harm = false;
  if (no_sj_polish) request.polish_scaled_jacobian = false;
  if (args.given("--floor")) {
    if (floor < 0) throw UsageError("--floor: must be >= 0");
    request.problem.floor = floor;
  }
  if (cull || no_cull) request.problem.cull = cull;
  if (args.given("--target-budget")) {
    if (!(target_budget >= 0.0 && target_budget <= 1e18 && target_budget == std::floor(target_budget)))
      throw UsageError("--target-budget: expected a whole number of cell-evaluations >= 0");
    request.options.target_budget = static_cast<long>(target_budget);
  }
  request.problem.measure = optimizers::parse_element_measure(measure);
  if (args.given("--gradient")) request.problem.gradient = optimizers::parse_gradient_mode(gradient);
  request.options.stop_at_target = !to_convergence;
  request.options.progress = !quiet && !json;
  request.options.interrupt = &interrupt_flag();
  auto parse_json = [](const std::string& option, const std::string& text) {
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw UsageError(option + ": not valid JSON: " + e.what());
    }
  };
  if (!settings_text.empty()) request.options.settings = parse_json("--settings", settings_text);
  if (!untangle_settings.empty()) request.untangling.settings = parse_json("--untangle-settings", untangle_settings);
  try {
    request.boundary = optimizers::parse_boundary_mode(boundary);
  } catch (const InputError& e) {
    throw UsageError(std::string("--boundary: ") + e.what());
  }
  if (!(request.feature_angle >= 1.0 && request.feature_angle <= 179.0))
    throw UsageError("--feature-angle: expected degrees in [1, 179]");
  if (!(request.surface_tolerance >= 0.0 && request.surface_tolerance <= 0.1))
    throw UsageError("--surface-tolerance: expected a fraction of the diagonal in [0, 0.1]");
  if (!(request.max_boundary_displacement >= 0.0 && request.max_boundary_displacement <= 1.0))
    throw UsageError("--max-boundary-displacement: expected a fraction of the diagonal in [0, 1]");
  if (args.given("--max-surface-deviation") && !(request.max_surface_deviation >= 0.0 && request.max_surface_deviation <= 1.0))
    throw UsageError("--max-surface-deviation: expected a fraction of the diagonal in [0, 1]");
  try {
    request.problem.target_matrix = metrics::parse_target_kind(target);
  } catch (const InputError& e) {
    throw UsageError(std::string("--target: ") + e.what());
  }
  try {
    request.untangle = optimizers::parse_untangle_mode(untangle);
    request.untangling.method = optimizers::parse_untangle_method(untangle_method);
  } catch (const InputError& e) {
    throw UsageError(std::string("--untangle: ") + e.what());
  }
  optimizers::make_optimizer(request.optimizer);  // unknown names fail before reading the mesh
  if (launched_by_mpirun()) {
    request.options.progress = request.options.progress && mpi_rank() == 0;
    const DistributedJob job{input, output, kind, fixed_nodeset, trace, json, quiet, request};
    if (const std::optional<int> code = optimize_distributed(job)) return *code;
  }

  InputMesh m = load_mesh(input, kind, quiet || json, fixed_nodeset);
  bool wrote = false;
  const optimizers::OptimizeResult result =
      m.hex ? run(*m.hex, request, output, write_partial, wrote) : run(*m.quad, request, output, write_partial, wrote);
  if (!trace.empty()) optimizers::write_trace_csv(trace, result.summary.trace);
  if (json) {
    nlohmann::json j = optimizers::to_json(result);
    j["input"] = input;
    j["output"] = wrote ? nlohmann::json(output) : nlohmann::json(nullptr);
    std::cout << j.dump(2) << "\n";
  } else if (!quiet) {
    print_summary(result, wrote ? output : std::string());
  }
  if (result.untangle_failed()) {
    const auto& u = *result.untangle;
    std::cerr << "hexshape: error: could not untangle " << input << ": " << u.summary.reason << "; "
              << (wrote ? "wrote the best mesh reached to " + output
                        : std::string("nothing written (--write-partial writes the best mesh reached)"))
              << "\n";
    return u.summary.status == optimizers::Status::kInterrupted ? kExitInterrupted : kExitUntangleFailed;
  }
  return result.interrupted() ? kExitInterrupted : kExitOk;
}

}  // namespace hexshape::cli
