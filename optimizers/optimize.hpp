#pragma once
// One call from a mesh to an optimized mesh: untangles it first when it is tangled (as CUBIT does
// before shape optimization; untangle.hpp), builds the Problem, runs the optimizer by name,
// writes the result back into the mesh, and measures the mesh before and after. The CLI's
// `optimize` command and the experiment runner both go through here.
#include "boundary/surface_deviation.hpp"
#include "metrics/quality.hpp"
#include "optimizers/optimizer.hpp"
#include "optimizers/sj_polish.hpp"
#include "optimizers/untangle.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace hexshape::optimizers {

// auto: untangle when some cell is tangled; always: run the untangling stage anyway (it returns
// at once on an untangled mesh); never: hand a tangled mesh to the optimizer, which refuses it.
enum class UntangleMode { kAuto, kAlways, kNever };
std::string to_string(UntangleMode m);
UntangleMode parse_untangle_mode(const std::string& text);  // "auto" | "always" | "never"

// fixed: boundary nodes never move; slide: they move on the input's boundary surface, feature
// curves and corners kept (boundary/surface_model.hpp), in untangling and shape stages alike.
enum class BoundaryMode { kFixed, kSlide };
std::string to_string(BoundaryMode m);
BoundaryMode parse_boundary_mode(const std::string& text);  // "fixed" | "slide"

struct UntangledStart;

struct OptimizeRequest {
  std::string metric = "condition";
  // A shape optimizer, or an untangling method ("untangle", "untangle-knupp",
  // "untangle-regularized"), which runs the untangling stage alone ("untangle": with the method
  // in `untangling`).
  std::string optimizer = "paper-cg";
  ProblemOptions problem;
  OptimizerOptions options;
  UntangleMode untangle = UntangleMode::kAuto;
  // Method and settings of the untangling stage. Its time limit, interruption flag, progress and
  // threads come from `options` and `problem` above; the shape stage gets the time that is left.
  UntangleOptions untangling;
  BoundaryMode boundary = BoundaryMode::kFixed;
  // Dihedral angle (degrees) above which a boundary edge is a feature, with boundary slide.
  double feature_angle = 35.0;
  // Never return a mesh whose min scaled Jacobian is lower or whose worst kappa/n is higher than
  // at the start of the shape stage: when the optimizer's result is worse on either, the result
  // is the point x0 + t (x1 - x0) with the largest t in (0, 1] that is no worse on both (t = 0:
  // the start), the sliding nodes projected back onto the surface. Where the two measures
  // conflict (stretched cells) this keeps the start's min SJ and improves kappa as far as that
  // allows. The fast preset sets it; --allow-worse clears it.
  bool do_no_harm = false;
  // After the shape stage (and do no harm), raise the smallest scaled Jacobians node by node
  // without raising the worst kappa/n (sj_polish.hpp; hex meshes). The fast preset sets it.
  bool polish_scaled_jacobian = false;
  // Keep the input's per-cell qualities in OptimizeResult::before_cells (40 bytes per cell,
  // held through the run; the experiment runner writes them, the CLI does not need them).
  bool keep_input_cells = false;
  // With boundary slide: how far (a fraction of the bounding-box diagonal) the polish may lift a
  // sliding node off the surface where no move on it raises the smallest SJ around the node
  // (SjPolishOptions::off_surface); 0 keeps every sliding node on the surface.
  double surface_tolerance = 0.01;
  // With boundary slide and the polish: boundary nodes that end farther than this (a fraction
  // of the diagonal) from their input position are pulled back towards it as far as the mesh's
  // min SJ and worst kappa/n allow (SjPolishOptions::max_displacement); 0: no pull.
  double max_boundary_displacement = 0.025;
  // With boundary slide and the polish: the polish keeps the two-sided distance between the
  // result's boundary and the input's (BoundaryReport::deviation's max) within this fraction of
  // the diagonal, or within what the shape stage left where that is more, point by point
  // (SjPolishOptions::max_deviation). Negative: the surface tolerance (a node lifted by it then
  // moves no input point farther from the boundary than it is itself allowed to go).
  double max_surface_deviation = -1.0;
  // Set: the shape stage starts from this (untangle_start() of the same mesh with the same
  // boundary mode and feature angle) instead of untangling the mesh again, so several
  // optimizers can be compared from one untangled start (the real-mesh study).
  std::shared_ptr<const UntangledStart> start;
};

// Where the shape stage starts: the untangled points (the input's when it was not tangled), the
// surface the boundary slides on (boundary slide: the input's, with the nodes still released
// from it after untangling marked as such), and the untangling stage's report.
struct UntangledStart {
  Eigen::Matrix3Xd points;
  std::shared_ptr<const boundary::SurfaceModel> surface;  // null with boundary fixed
  std::optional<UntangleResult> untangle;                 // unset: the mesh was not tangled
  double cpu_seconds = 0;  // of the whole untangling (both tries), the process's CPU time
};

// The untangling part of optimize() alone: what `optimize` does before its shape stage (the
// untangling stage when the mesh is tangled; with boundary slide, local tries around the cells
// still tangled, then a try with their nodes released from the surface: optimize.cpp,
// untangle_stage). `mesh` is not changed.
template <int K>
UntangledStart untangle_start(const mesh::CellMesh<K>& mesh, const OptimizeRequest& request);

// The polish's bound on the two-sided surface distance (SjPolishOptions::max_deviation) for a
// request: max_surface_deviation, or the surface tolerance when that is negative.
double surface_deviation_bound(const OptimizeRequest& request);

// What do-no-harm did (OptimizeRequest::do_no_harm).
struct NoHarmReport {
  bool applied = false;  // the optimizer's result was worse on a measure, so it was pulled back
  double t = 1.0;        // the fraction of the optimizer's move kept
  std::string reason;    // one line
};

// What the sliding boundary did: the surface it slid on and how far the result's boundary lies
// from the input's (two-sided, fractions of the bounding-box diagonal; per node in absolute units).
struct BoundaryReport {
  double feature_angle = 0;
  int patches = 0, curves = 0, corners = 0, sliding_nodes = 0;
  // Nodes of cells sliding could not untangle, set free of the surface for a second try.
  int released_nodes = 0;
  boundary::SurfaceDeviation deviation;
};

struct OptimizeResult {
  Summary summary;
  // The input's and the returned mesh's quality: each from one assessment of that mesh state
  // (metrics::QualityAssessment), the summary here and every cell's measures (the output arrays,
  // metrics::quality_fields).
  metrics::QualitySummary before, after;
  std::vector<metrics::ElementQuality> before_cells, after_cells;
  int active_cells = 0;  // elements in the objective after culling
  int free_nodes = 0;    // nodes that could move after culling
  // Set when the untangling stage ran.
  std::optional<UntangleResult> untangle;
  // The shape stage ran and `summary` is its Summary; otherwise the run ended with the
  // untangling stage (an untangling optimizer, or a failure) and `summary` is that stage's.
  bool shape_stage = false;
  // Set with boundary slide.
  std::optional<BoundaryReport> boundary;
  // Set when do_no_harm was asked for and the shape stage ran.
  std::optional<NoHarmReport> no_harm;
  // The shape stage's target matrices (ProblemOptions::target_matrix).
  metrics::TargetKind target_matrix = metrics::TargetKind::kIdeal;
  // Set when the scaled-Jacobian polish ran.
  std::optional<SjPolishReport> sj_polish;
  // A distributed run (cli/distributed.hpp): the cells each process owned; empty on one process.
  std::vector<int> elements_per_rank;

  // The untangling stage ran and left tangled elements: the shape stage did not run and the mesh
  // holds the best iterate reached.
  bool untangle_failed() const { return untangle && !untangle->success(); }
  bool interrupted() const { return summary.status == Status::kInterrupted; }
};

template <int K>
OptimizeResult optimize(mesh::CellMesh<K>& mesh, const OptimizeRequest& request);

// OptimizeRequest::do_no_harm: `mesh` holds the optimizer's result (assessed as `after`); moves
// it back towards `start` to the largest fraction t of the move that is no worse than the start
// on either measure: t on a grid of sixteenths, then refined by bisection towards the next worse
// t. Each trial is assessed once; `after` becomes the assessment of the mesh returned (the
// start, assessed again, when nothing of the move is kept: only the start's summary is held
// through the run). (A distributed run from one file applies it on rank 0; one from per-rank
// pieces uses the overload below.)
template <int K>
NoHarmReport keep_no_worse(mesh::CellMesh<K>& mesh, const Eigen::Matrix3Xd& start,
                           const metrics::QualitySummary& start_quality, const boundary::SurfaceModel* surface,
                           metrics::QualityAssessment& after);
// The same search over any mesh state: place(t) moves the mesh to the fraction t of the move
// and assesses it (a distributed run reduces the summary over its ranks there); move_to(t) moves
// it without assessing (t = 0: back to the start exactly).
NoHarmReport keep_no_worse(const std::function<metrics::QualityAssessment(double)>& place,
                           const std::function<void(double)>& move_to, const metrics::QualitySummary& start_quality,
                           metrics::QualityAssessment& after);

// {status, reason, optimizer, iterations, evaluations, gradient_evaluations, seconds,
//  cpu_seconds, active_cells, free_nodes, total_seconds (untangling included), interrupted,
//  untangle (null when it did not run), boundary ({mode: fixed} or the slide's report), target,
//  before, after, summary}; before/after as `hexshape quality --json`. status, iterations and
//  the rest are the shape stage's (the untangling stage's when it failed or ran alone).
nlohmann::json to_json(const OptimizeResult& result, bool with_trace = false);

// {max, mean, max_forward, max_backward, diagonal}: a boundary deviation as every report gives it.
nlohmann::json to_json(const boundary::SurfaceDeviation& deviation);

}  // namespace hexshape::optimizers
