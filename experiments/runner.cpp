#include "experiments/runner.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"
#include "metrics/registry.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hexshape::experiments {
namespace {

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
Json optional_number(const std::optional<double>& v) { return v ? number_or_null(*v) : Json(nullptr); }

std::string run_id(int index, int total) {
  const int width = std::max(3, static_cast<int>(std::to_string(std::max(total - 1, 0)).size()));
  std::string s = std::to_string(index);
  return std::string(width - std::min<int>(width, s.size()), '0') + s;
}

// F without the floor over the same culled list and free nodes, at the initial and final points
// (with slide, every node at its final point).
template <int K>
void unfloored_objective(const mesh::CellMesh<K>& initial, const Eigen::Matrix3Xd& final_points,
                         const optimizers::OptimizeRequest& request, RunRecord& rec) {
  optimizers::ProblemOptions options = request.problem;
  options.floor = 0.0;
  const std::unique_ptr<optimizers::Problem> problem =
      optimizers::make_problem(initial, request.metric, options, rec.result.before_cells);
  if (problem->num_active_cells() == 0) return;
  Eigen::VectorXd x = problem->initial_point();
  rec.unfloored_initial = problem->value(x.data());
  if (request.boundary == optimizers::BoundaryMode::kSlide) {
    // The boundary nodes moved too (they are not the problem's variables without the surface):
    // the same cells and free nodes (culled from the input's qualities) at the final points.
    mesh::CellMesh<K> final_mesh = initial;
    final_mesh.points = final_points;
    const std::unique_ptr<optimizers::Problem> at_end =
        optimizers::make_problem(final_mesh, request.metric, options, rec.result.before_cells);
    rec.unfloored_final = at_end->value(at_end->initial_point().data());
    return;
  }
  const auto& nodes = problem->free_nodes().nodes;
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) x.segment<3>(3 * i) = final_points.col(nodes[i]);
  rec.unfloored_final = problem->value(x.data());
}

// `qualities`: the mesh's cell qualities from its one assessment (OptimizeResult).
template <int K>
void write_run_mesh(const std::filesystem::path& path, const mesh::CellMesh<K>& m,
                    const std::vector<metrics::ElementQuality>& qualities) {
  mesh::WriteOptions write;
  write.cell_fields = metrics::quality_fields(qualities);
  mesh::write_mesh(path, m, write);
}

template <int K>
void run_cells(mesh::CellMesh<K>& m, const BuiltMesh& built, const optimizers::OptimizeRequest& request,
               const RunContext& context, const Outputs& outputs, RunRecord& rec) {
  const mesh::CellMesh<K> initial = m;
  if constexpr (K == 8) rec.result = context.optimize_hex ? context.optimize_hex(m, request) : optimizers::optimize(m, request);
  else rec.result = context.optimize_quad ? context.optimize_quad(m, request) : optimizers::optimize(m, request);
  unfloored_objective(initial, m.points, request, rec);
  if (m.num_points() > 0) rec.max_displacement = (m.points - initial.points).colwise().norm().maxCoeff();
  if (built.unperturbed) {
    const Eigen::VectorXd d = (m.points - *built.unperturbed).colwise().norm();
    rec.grid_distance_max = d.size() ? d.maxCoeff() : 0.0;
    rec.grid_distance_rms = d.size() ? std::sqrt(d.squaredNorm() / d.size()) : 0.0;
  }
  if (!context.out_dir.empty() && outputs.meshes != "none") {
    const std::string ext = "." + outputs.format;
    if (outputs.meshes == "initial-and-final") {
      const std::string name = "mesh-" + rec.id + "-initial" + ext;
      write_run_mesh(context.out_dir / name, initial, rec.result.before_cells);
      rec.files.push_back(name);
    }
    const std::string name = "mesh-" + rec.id + ext;
    write_run_mesh(context.out_dir / name, m, rec.result.after_cells);
    rec.files.push_back(name);
  }
  if (context.keep_meshes) {
    BuiltMesh before;
    before.mesh = initial;
    before.unperturbed = built.unperturbed;
    before.spacing = built.spacing;
    rec.initial_mesh = std::move(before);
    BuiltMesh after;
    after.mesh = m;
    after.unperturbed = built.unperturbed;
    after.spacing = built.spacing;
    rec.final_mesh = std::move(after);
  }
}

void write_outputs(const ExperimentSpec& spec, const ExperimentResult& result, const RunContext& context) {
  if (!context.out_dir.empty() && spec.outputs.summary)
    mesh::write_file_atomically(context.out_dir / "summary.csv", summary_csv(result));
  if (context.checkpoint) context.checkpoint(result_to_json(spec, result));
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "" : (v > 0 ? "inf" : "-inf");
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

std::string csv_optional(const std::optional<double>& v) { return v ? csv_number(*v) : ""; }

}  // namespace

ExperimentResult run_experiment(const ExperimentSpec& spec, const RunContext& context) {
  ExperimentResult result;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  if (!context.out_dir.empty()) std::filesystem::create_directories(context.out_dir);
  const int total = static_cast<int>(spec.runs.size());
  write_outputs(spec, result, context);  // results.json says "running" from the start
  for (int index = 0; index < total; ++index) {
    if (context.stop_requested ? context.stop_requested() : context.interrupt && context.interrupt->load()) {
      result.status = "interrupted";
      break;
    }
    const RunSpec& run = spec.runs[index];
    RunRecord rec;
    rec.id = run_id(index, total);
    rec.run = run;
    const auto run_start = std::chrono::steady_clock::now();
    optimizers::OptimizeRequest request = run.request;
    if (request.problem.threads == 0) request.problem.threads = context.threads;
    request.keep_input_cells = true;  // the unfloored objective and the initial mesh's cell fields
    request.options.interrupt = context.interrupt;
    request.options.progress = !context.quiet;
    if (!context.quiet)
      std::fprintf(stderr, "[%d/%d] run %s: %s%s%s\n", index + 1, total, rec.id.c_str(), run.mesh.describe().c_str(),
                   run.label.empty() ? "" : ", ", run.label.c_str());
    try {
      BuiltMesh built = build_mesh(run.mesh);
      rec.spacing = built.spacing;
      rec.quad = std::holds_alternative<mesh::QuadMesh>(built.mesh);
      if (auto* hex = std::get_if<mesh::HexMesh>(&built.mesh)) run_cells(*hex, built, request, context, spec.outputs, rec);
      else run_cells(std::get<mesh::QuadMesh>(built.mesh), built, request, context, spec.outputs, rec);
      rec.interrupted = rec.result.summary.status == optimizers::Status::kInterrupted;
      rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
      if (!context.out_dir.empty() && spec.outputs.trace) {
        const std::string name = "trace-" + rec.id + ".csv";
        optimizers::write_trace_csv(context.out_dir / name, rec.result.summary.trace);
        rec.files.push_back(name);
      }
    } catch (const std::exception& e) {
      result.status = "failed";
      result.error = "run " + rec.id + " (" + run.mesh.describe() + (run.label.empty() ? "" : ", " + run.label) + "): " + e.what();
      result.seconds = elapsed();
      write_outputs(spec, result, context);
      throw InputError(result.error);
    }
    if (!context.quiet) {
      const auto& r = rec.result;
      std::fprintf(stderr, "[%d/%d] run %s: %s after %d iterations, worst %.4g -> %.4g, %.2f s\n", index + 1, total,
                   rec.id.c_str(), optimizers::to_string(r.summary.status).c_str(), r.summary.iterations,
                   r.before.condition.max, r.after.condition.max, rec.seconds);
    }
    const bool interrupted = rec.interrupted;
    result.runs.push_back(std::move(rec));
    if (interrupted) result.status = "interrupted";
    result.seconds = elapsed();
    write_outputs(spec, result, context);
    if (interrupted) break;
  }
  result.seconds = elapsed();
  write_outputs(spec, result, context);
  return result;
}

Json run_to_json(const RunRecord& rec) {
  const auto& r = rec.result;
  Json j = optimizers::to_json(r, false);
  j["id"] = rec.id;
  j["point"] = rec.run.point;
  j["repetition"] = rec.run.repetition;
  j["seed"] = rec.run.seed ? Json(*rec.run.seed) : Json(nullptr);
  j["label"] = rec.run.label;
  j["parameters"] = rec.run.parameters;
  j["spec"] = rec.run.resolved;
  j["interrupted"] = rec.interrupted;
  j["mesh"] = {{"source", rec.run.mesh.describe()},
               {"kind", rec.quad ? "quad" : "hex"},
               {"cells", r.before.cells},
               {"nodes", r.before.nodes},
               {"spacing", rec.spacing > 0 ? Json(rec.spacing) : Json(nullptr)}};
  j["objective"] = {{"initial", number_or_null(r.summary.initial_objective)},
                    {"final", number_or_null(r.summary.final_objective)}};
  j["objective_unfloored"] = {{"initial", optional_number(rec.unfloored_initial)},
                              {"final", optional_number(rec.unfloored_final)}};
  j["max_displacement"] = rec.max_displacement;
  j["grid_distance"] = {{"max", optional_number(rec.grid_distance_max)},
                        {"rms", optional_number(rec.grid_distance_rms)},
                        {"max_over_h", rec.grid_distance_max && rec.spacing > 0 ? Json(*rec.grid_distance_max / rec.spacing)
                                                                                : Json(nullptr)}};
  j["files"] = rec.files;
  j["run_seconds"] = rec.seconds;
  return j;
}

Json result_to_json(const ExperimentSpec& spec, const ExperimentResult& result) {
  Json runs = Json::array();
  for (const auto& r : result.runs) runs.push_back(run_to_json(r));
  Json j = {{"status", result.status},
            {"points", spec.points},
            {"repetitions", spec.repetitions},
            {"planned_runs", spec.runs.size()},
            {"finished_runs", result.runs.size()},
            {"seconds", result.seconds},
            {"runs", std::move(runs)}};
  if (!result.error.empty()) j["error"] = result.error;
  return j;
}

std::string summary_csv(const ExperimentResult& result) {
  std::ostringstream out;
  out << "run,point,repetition,seed,label,mesh,cells,nodes,metric,optimizer,p,floor,measure,gradient,"
         "active_cells,free_nodes,status,iterations,evaluations,gradient_evaluations,wall_seconds,cpu_seconds,"
         "objective_initial,objective_final,unfloored_initial,unfloored_final,worst_before,worst_after,mean_before,"
         "mean_after,rms_max_before,rms_max_after,min_sj_before,min_sj_after,tangled_after,max_displacement,"
         "grid_distance_max_over_h\n";
  for (const auto& rec : result.runs) {
    const auto& r = rec.result;
    const auto& p = rec.run.request.problem;
    const double floor = p.floor.value_or(metrics::default_floor(rec.run.request.metric, p.p));
    out << rec.id << ',' << rec.run.point << ',' << rec.run.repetition << ','
        << (rec.run.seed ? std::to_string(*rec.run.seed) : "") << ',' << csv_field(rec.run.label) << ','
        << csv_field(rec.run.mesh.describe()) << ',' << r.before.cells << ',' << r.before.nodes << ','
        << rec.run.request.metric << ',' << csv_field(rec.run.request.optimizer) << ',' << csv_number(p.p) << ','
        << csv_number(floor) << ',' << optimizers::to_string(p.measure) << ',' << optimizers::to_string(p.gradient) << ','
        << r.active_cells << ',' << r.free_nodes << ','
        << optimizers::to_string(r.summary.status) << ',' << r.summary.iterations << ',' << r.summary.evaluations << ','
        << r.summary.gradient_evaluations << ',' << csv_number(r.summary.wall_seconds) << ','
        << csv_number(r.summary.cpu_seconds) << ',' << csv_number(r.summary.initial_objective) << ','
        << csv_number(r.summary.final_objective) << ',' << csv_optional(rec.unfloored_initial) << ','
        << csv_optional(rec.unfloored_final) << ',' << csv_number(r.before.condition.max) << ','
        << csv_number(r.after.condition.max) << ',' << csv_number(r.before.condition.mean) << ','
        << csv_number(r.after.condition.mean) << ',' << csv_number(r.before.rms_condition.max) << ','
        << csv_number(r.after.rms_condition.max) << ',' << csv_number(r.before.scaled_jacobian.min) << ','
        << csv_number(r.after.scaled_jacobian.min) << ',' << r.after.tangled << ',' << csv_number(rec.max_displacement)
        << ','
        << (rec.grid_distance_max && rec.spacing > 0 ? csv_number(*rec.grid_distance_max / rec.spacing) : "") << '\n';
  }
  return out.str();
}

}  // namespace hexshape::experiments
