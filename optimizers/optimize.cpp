#include "optimizers/optimize.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/untangle_stage.hpp"
#include <ctime>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include <cstdio>
#include <utility>
#include <functional>

namespace hexshape::optimizers {
namespace {

// Worse: tangled, a lower min scaled Jacobian or a higher worst kappa/n than the start.
bool worse(const metrics::QualitySummary& q, const metrics::QualitySummary& start) {
  return q.tangled > start.tangled || q.scaled_jacobian.min < start.scaled_jacobian.min ||
         q.condition.max > start.condition.max;
}

nlohmann::json boundary_json(const OptimizeResult& r) {
  if (!r.boundary) return {{"mode", "fixed"}};
  const BoundaryReport& b = *r.boundary;
  return {{"mode", "slide"},
          {"feature_angle", b.feature_angle},
          {"patches", b.patches},
          {"curves", b.curves},
          {"corners", b.corners},
          {"sliding_nodes", b.sliding_nodes},
          {"released_nodes", b.released_nodes},
          {"deviation", to_json(b.deviation)}};
}

}  // namespace

std::string to_string(UntangleMode m) {
  switch (m) {
    case UntangleMode::kAuto: return "auto";
    case UntangleMode::kAlways: return "always";
    case UntangleMode::kNever: return "never";
  }
  return "auto";
}

std::string to_string(BoundaryMode m) { return m == BoundaryMode::kSlide ? "slide" : "fixed"; }

BoundaryMode parse_boundary_mode(const std::string& text) {
  if (text == "fixed") return BoundaryMode::kFixed;
  if (text == "slide") return BoundaryMode::kSlide;
  throw InputError("boundary: expected 'fixed' or 'slide', got '" + text + "'");
}

UntangleMode parse_untangle_mode(const std::string& text) {
  if (text == "auto") return UntangleMode::kAuto;
  if (text == "always") return UntangleMode::kAlways;
  if (text == "never") return UntangleMode::kNever;
  throw InputError("untangle: expected 'auto', 'always' or 'never', got '" + text + "'");
}

NoHarmReport keep_no_worse(const std::function<metrics::QualityAssessment(double)>& place,
                           const std::function<void(double)>& move_to, const metrics::QualitySummary& at_start,
                           metrics::QualityAssessment& after) {
  NoHarmReport report;
  if (!worse(after.summary, at_start)) return report;
  double good = 0.0, bad = 1.0;
  metrics::QualityAssessment best;
  for (int k = 15; k >= 1; --k) {
    metrics::QualityAssessment q = place(k / 16.0);
    if (!worse(q.summary, at_start)) {
      good = k / 16.0;
      best = std::move(q);
      bad = (k + 1) / 16.0;
      break;
    }
  }
  for (int i = 0; i < 4 && good > 0.0; ++i) {
    const double t = 0.5 * (good + bad);
    metrics::QualityAssessment q = place(t);
    if (worse(q.summary, at_start)) {
      bad = t;
    } else {
      good = t;
      best = std::move(q);
    }
  }
  if (good > 0.0) {
    move_to(good);
  } else {
    best = place(0.0);  // the start, assessed again (only its summary was kept)
  }
  char line[320];
  std::snprintf(line, sizeof line,
                "do no harm: the optimizer's result had min scaled Jacobian %.4g and worst condition %.4g against "
                "%.4g and %.4g at the start, so %.0f%% of its move was kept (--allow-worse keeps it all)",
                after.summary.scaled_jacobian.min, after.summary.condition.max, at_start.scaled_jacobian.min,
                at_start.condition.max, 100.0 * good);
  after = std::move(best);
  report.applied = true;
  report.t = good;
  report.reason = line;
  return report;
}

template <int K>
NoHarmReport keep_no_worse(mesh::CellMesh<K>& mesh, const Eigen::Matrix3Xd& start,
                           const metrics::QualitySummary& at_start, const boundary::SurfaceModel* surface,
                           metrics::QualityAssessment& after) {
  if (!worse(after.summary, at_start)) return {};
  const Eigen::Matrix3Xd end = mesh.points;
  auto move_to = [&](double t) {
    if (t == 0.0) {
      mesh.points = start;
      return;
    }
    mesh.points = start + t * (end - start);
    if (surface)
      for (int v = 0; v < mesh.num_points(); ++v) {
        const boundary::NodeKind k = surface->kind(v);
        if (k == boundary::NodeKind::kSurface || k == boundary::NodeKind::kFeature)
          mesh.points.col(v) = surface->project(v, mesh.points.col(v));
      }
  };
  auto place = [&](double t) {
    move_to(t);
    return metrics::assess(mesh);
  };
  return keep_no_worse(place, move_to, at_start, after);
}

template NoHarmReport keep_no_worse(mesh::CellMesh<8>&, const Eigen::Matrix3Xd&, const metrics::QualitySummary&,
                                    const boundary::SurfaceModel*, metrics::QualityAssessment&);
template NoHarmReport keep_no_worse(mesh::CellMesh<4>&, const Eigen::Matrix3Xd&, const metrics::QualitySummary&,
                                    const boundary::SurfaceModel*, metrics::QualityAssessment&);

namespace {

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <int K>
std::shared_ptr<const boundary::SurfaceModel> input_surface(const mesh::CellMesh<K>& mesh, const OptimizeRequest& request) {
  if (request.boundary != BoundaryMode::kSlide) return nullptr;
  if constexpr (K == 4) {
    throw InputError("boundary slide: a quad mesh is a surface itself; its boundary stays fixed (use a hex mesh)");
  } else {
    return std::make_shared<const boundary::SurfaceModel>(mesh, boundary::SurfaceModelOptions{request.feature_angle, {}});
  }
}

bool needs_untangling(int tangled, const OptimizeRequest& request) {
  return request.untangle == UntangleMode::kAlways || (request.untangle != UntangleMode::kNever && tangled > 0);
}

}  // namespace

namespace {

// `after`, the assessment of `mesh` with its points at `before`, made that of `mesh` as it is:
// the cells with a node whose position changed (bit for bit) are measured again, then the
// summary. The same as metrics::assess(mesh), in a pass over the moved cells only.
template <int K>
void reassess_moved(const mesh::CellMesh<K>& mesh, const Eigen::Matrix3Xd& before, int threads,
                    metrics::QualityAssessment& after) {
  const int n = mesh.num_points();
  std::vector<std::uint8_t> moved(n);
  for (int v = 0; v < n; ++v) moved[v] = std::memcmp(mesh.points.col(v).data(), before.col(v).data(), 3 * sizeof(double)) != 0;
  std::vector<int> cells;
  for (int c = 0; c < mesh.num_cells(); ++c)
    if (std::any_of(mesh.cells[c].begin(), mesh.cells[c].end(), [&](int v) { return moved[v] != 0; })) cells.push_back(c);
  metrics::update_cell_qualities<K>(mesh.points, mesh.cells, cells, after.cells, threads);
  after.summary = metrics::summarize(after.cells, after.summary.nodes);
}

}  // namespace

template <int K>
UntangledStart untangle_start(const mesh::CellMesh<K>& mesh, const OptimizeRequest& request) {
  const double cpu = process_cpu_seconds();
  UntangledStart start;
  start.surface = input_surface(mesh, request);
  mesh::CellMesh<K> m = mesh;
  if (needs_untangling(count_tangled(m), request))
    start.untangle = untangle_stage(m, request, nullptr, start.surface);
  start.points = std::move(m.points);
  start.cpu_seconds = process_cpu_seconds() - cpu;
  return start;
}

double surface_deviation_bound(const OptimizeRequest& request) {
  return request.max_surface_deviation >= 0.0 ? request.max_surface_deviation : request.surface_tolerance;
}

template UntangledStart untangle_start(const mesh::CellMesh<8>&, const OptimizeRequest&);
template UntangledStart untangle_start(const mesh::CellMesh<4>&, const OptimizeRequest&);

template <int K>
OptimizeResult optimize(mesh::CellMesh<K>& mesh, const OptimizeRequest& request) {
  OptimizeResult result;
  // Each mesh state is assessed once (metrics::assess, Problem::assessment): the input here, the
  // untangled mesh when untangling ran, the result (and each do-no-harm trial).
  metrics::QualityAssessment initial = metrics::assess(mesh);
  result.before = initial.summary;
  if (request.keep_input_cells) result.before_cells = initial.cells;
  const auto finish = [&](metrics::QualityAssessment after) {
    result.after = std::move(after.summary);
    result.after_cells = std::move(after.cells);
  };
  result.target_matrix = request.problem.target_matrix;
  std::unique_ptr<Optimizer> optimizer = make_optimizer(request.optimizer);
  // An untangling optimizer is the untangling stage alone.
  const auto* untangler = dynamic_cast<const UntangleOptimizer*>(optimizer.get());
  OptimizerOptions options = request.options;
  ProblemOptions problem_options = request.problem;

  // The surface to slide on is the input's, before any stage moves a node.
  std::shared_ptr<const boundary::SurfaceModel> surface;
  std::optional<mesh::CellMesh<K>> input;
  if (request.boundary == BoundaryMode::kSlide) {
    if (!request.start) surface = input_surface(mesh, request);
    if constexpr (K == 8) input = mesh;
  }
  const auto report_boundary = [&]() {
    if constexpr (K == 8) {
      if (!surface) return;
      BoundaryReport b;
      b.feature_angle = request.feature_angle;
      b.patches = surface->num_patches();
      b.curves = surface->num_curves();
      b.corners = surface->count(boundary::NodeKind::kCorner);
      b.sliding_nodes = surface->count(boundary::NodeKind::kSurface) + surface->count(boundary::NodeKind::kFeature);
      b.released_nodes = surface->count(boundary::NodeKind::kReleased);
      b.deviation = boundary::surface_deviation(*input, mesh);
      result.boundary = std::move(b);
    }
  };
  const auto untangling_failed = [&]() {
    result.summary = result.untangle->summary;
    result.summary.reason =
        (result.untangle->success() ? "untangled: " : "could not untangle: ") + result.untangle->summary.reason;
    finish(metrics::assess(mesh));
    report_boundary();
    return result;
  };

  if (request.start) {
    const UntangledStart& start = *request.start;
    if (start.points.cols() != mesh.num_points())
      throw InputError("optimize: the untangled start was made from another mesh (" + std::to_string(start.points.cols()) +
                       " points, the mesh has " + std::to_string(mesh.num_points()) + ")");
    if ((start.surface != nullptr) != (request.boundary == BoundaryMode::kSlide))
      throw InputError("optimize: the untangled start was made with another boundary mode");
    if (untangler) throw InputError("optimize: an untangled start is for a shape optimizer, not " + request.optimizer);
    mesh.points = start.points;
    surface = start.surface;
    result.untangle = start.untangle;
    if (result.untangle && !result.untangle->success()) return untangling_failed();
  } else if (untangler || needs_untangling(count_tangled(mesh), request)) {
    result.untangle = untangle_stage(mesh, request, untangler, surface);
    if (untangler || !result.untangle->success()) return untangling_failed();
    options.time_limit -= result.untangle->summary.wall_seconds;
  }
  problem_options.surface = surface;
  // worst-cg's presmoothing and the polish sweep the same node colours: computed once a run.
  if (!problem_options.colours) problem_options.colours = std::make_shared<NodeColourCache>();

  std::optional<metrics::QualityAssessment> untangled;
  if (result.untangle) untangled = metrics::assess(mesh);
  metrics::QualityAssessment& start_quality = untangled ? *untangled : initial;
  const metrics::QualitySummary start_summary = start_quality.summary;
  std::unique_ptr<Problem> problem;
  try {
    // The start's cells move into the problem (its assessment, updated in place): one copy of
    // the per-cell qualities is alive during the run.
    problem = make_problem(mesh, request.metric, problem_options, std::move(start_quality.cells));
  } catch (const InputError& e) {
    if (request.untangle != UntangleMode::kNever) throw;
    throw InputError(std::string(e.what()) + " (--untangle never)");
  }
  result.active_cells = problem->num_active_cells();
  result.free_nodes = problem->num_free_nodes();
  Eigen::VectorXd x = problem->initial_point();
  result.summary = optimizer->minimize(*problem, x, options);
  result.shape_stage = true;
  // mesh.points stays the start during the run (no copy of it alive at the peak).
  Eigen::Matrix3Xd end = problem->points_at(x.data());
  metrics::QualityAssessment after = problem->release_assessment(x.data());
  problem.reset();  // its arrays are larger than the mesh: freed before the checks below allocate theirs
  const Eigen::Matrix3Xd start = std::exchange(mesh.points, std::move(end));
  if (request.do_no_harm) {
    result.no_harm = keep_no_worse(mesh, start, start_summary, surface.get(), after);
    if (result.no_harm->applied) result.summary.reason += (result.summary.reason.empty() ? "" : "; ") + result.no_harm->reason;
  }
  if (request.polish_scaled_jacobian && K == 8 && after.summary.tangled == 0) {
    SjPolishOptions polish;
    polish.surface = surface;
    polish.off_surface = request.surface_tolerance;
    polish.max_displacement = request.max_boundary_displacement;
    polish.max_deviation = surface_deviation_bound(request);
    if (input) polish.anchor = &input->points;
    polish.time_limit = options.time_limit - result.summary.wall_seconds;
    polish.interrupt = options.interrupt;
    polish.threads = request.problem.threads;
    polish.colours = problem_options.colours;
    const Eigen::Matrix3Xd unpolished = mesh.points;
    const SjPolishReport& p = *(result.sj_polish = polish_scaled_jacobian(mesh, polish));
    // `after` is the unpolished mesh's assessment: the cells with a node the polish moved are
    // measured again (the same kernel as a whole assessment, so the same bits), the others kept.
    if (p.moves > 0) reassess_moved(mesh, unpolished, request.problem.threads, after);
    result.summary.reason += (result.summary.reason.empty() ? "" : "; ") + describe(p);
  }
  finish(std::move(after));
  report_boundary();
  return result;
}

template OptimizeResult optimize(mesh::CellMesh<8>&, const OptimizeRequest&);
template OptimizeResult optimize(mesh::CellMesh<4>&, const OptimizeRequest&);

nlohmann::json to_json(const OptimizeResult& r, bool with_trace) {
  nlohmann::json j = {{"status", to_string(r.summary.status)},
          {"reason", r.summary.reason},
          {"optimizer", r.summary.optimizer},
          {"iterations", r.summary.iterations},
          {"evaluations", r.summary.evaluations},
          {"gradient_evaluations", r.summary.gradient_evaluations},
          {"seconds", r.summary.wall_seconds},
          {"cpu_seconds", r.summary.cpu_seconds},
          {"active_cells", r.active_cells},
          {"free_nodes", r.free_nodes},
          {"total_seconds", r.summary.wall_seconds + (r.untangle && r.shape_stage ? r.untangle->summary.wall_seconds : 0.0)},
          {"interrupted", r.interrupted()},
          {"untangle", r.untangle ? to_json(*r.untangle) : nlohmann::json(nullptr)},
          {"boundary", boundary_json(r)},
          {"target", metrics::to_string(r.target_matrix)},
          {"do_no_harm", r.no_harm ? nlohmann::json{{"applied", r.no_harm->applied}, {"kept", r.no_harm->t},
                                                    {"reason", r.no_harm->reason}}
                                   : nlohmann::json(nullptr)},
          {"sj_polish", r.sj_polish ? nlohmann::json{{"min_scaled_jacobian", {{"before", r.sj_polish->min_sj_before}, {"after", r.sj_polish->min_sj_after}}},
                                                     {"worst_condition", {{"before", r.sj_polish->worst_condition_before}, {"after", r.sj_polish->worst_condition_after}}},
                                                     {"sweeps", r.sj_polish->sweeps},
                                                     {"moves", r.sj_polish->moves},
                                                     {"visits", r.sj_polish->visits},
                                                     {"skipped_visits", r.sj_polish->skipped},
                                                     {"lifted_nodes", r.sj_polish->lifted},
                                                     {"pulled_nodes", r.sj_polish->pulled},
                                                     {"deviation_refusals", r.sj_polish->deviation_refusals},
                                                     {"seconds", r.sj_polish->seconds}}
                                    : nlohmann::json(nullptr)},
          {"before", metrics::to_json(r.before)},
          {"after", metrics::to_json(r.after)},
          {"summary", to_json(r.summary, with_trace)}};
  if (!r.elements_per_rank.empty()) {
    j["ranks"] = r.elements_per_rank.size();
    j["elements_per_rank"] = r.elements_per_rank;
  }
  return j;
}

nlohmann::json to_json(const boundary::SurfaceDeviation& d) {
  return {{"max", d.max}, {"mean", d.mean}, {"max_forward", d.max_forward}, {"max_backward", d.max_backward},
          {"diagonal", d.diagonal}};
}

}  // namespace hexshape::optimizers
