#pragma once
// Untangling: moves the free nodes of a mesh (boundary nodes and nodes flagged `fixed` stay)
// until no corner determinant is <= 0, so that the paper's shape optimization, which assumes an
// untangled start (Section 2; CUBIT untangles first with the paper's Ref. 14), can run. Like
// CUBIT, `optimize` calls this before improving shape when the input is tangled.
//
// Methods (objectives in untangle_problem.hpp, both minimized by the minimizer's L-BFGS with a
// strong Wolfe line search, untangle_stages.hpp):
//   knupp        Knupp 2001: F = mean over corners of ((|alpha - beta| - (alpha - beta)) / beta)^q,
//                beta a fraction of the mean |corner determinant|. Stops once F = 0 (every
//                alpha >= beta) or F stops decreasing; if still tangled, retries with beta / 4.
//   regularized  Escobar et al. 2003: mean over corners of the mean ratio (or condition number)
//                with alpha replaced by h(alpha) = (alpha + sqrt(alpha^2 + 4 delta^2)) / 2, delta
//                from the most negative determinant, delta^2 = eps (eps - alpha_min), never
//                increasing; untangles and smooths at once, and keeps smoothing for a while
//                once untangled (smooth_iterations).
//   auto         regularized, then knupp from the best iterate if it stalls while still tangled.
//
// Why regularized is the default (measured, one thread): it untangled every one of 2,730
// tangled inputs tried (grids of 4^3-16^3 hexes and 8^2-20^2 quads with interior nodes thrown
// 0.6-10 h, the gmsh cube_subdiv mesh thrown 1-2 h), in about a third of Knupp's iterations, and
// leaves a smoothed mesh (the perturbed grids come back exactly; pave2 ends at worst-corner
// kappa/3 1.87 before any shape step). Knupp fails on hex grids thrown 5 h or more (folded
// regions whose corners are all positive are a flat zero of its function) and on 2 of 30
// cube_subdiv meshes thrown 2 h. Knupp's strength is locality: it moves only nodes near
// tangled cells (274 of pave2's 2104 free nodes, against all of them), which is what an
// untangle-only repair of a mesh one wants to keep should do (`--optimizer untangle-knupp`).
//
// Untangling is an ordinary stage with the shape stages' Summary and Status: converged (no
// corner determinant <= 0 left, or none to begin with), failed (a tangled corner has no free
// node, known before any iteration: "impossible"; or the methods stop decreasing their
// objective with tangled cells left: "stalled"), or the limit that stopped it; every run is
// bounded by iteration and time limits. The stage runs under the optimizer names "untangle",
// "untangle-knupp" and "untangle-regularized" (UntangleOptimizer below) and, before a shape
// stage, whenever the input is tangled.
#include "mesh/cell_mesh.hpp"
#include "optimizers/optimizer.hpp"
#include "optimizers/untangle_problem.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hexshape::optimizers {

enum class UntangleMethod { kAuto, kKnupp, kRegularized };
std::string to_string(UntangleMethod m);
UntangleMethod parse_untangle_method(const std::string& text);  // "auto" | "knupp" | "regularized"

struct UntangleOptions {
  UntangleMethod method = UntangleMethod::kAuto;
  double time_limit = std::numeric_limits<double>::infinity();  // wall seconds
  int max_iterations = 5000;  // L-BFGS iterations over all stages
  const std::atomic<bool>* interrupt = nullptr;
  bool progress = false;  // one line per stage on stderr
  int threads = 0;        // 0: OpenMP's default
  // Set: boundary nodes slide on this surface of the mesh (node_map.hpp); unset: they stay.
  std::shared_ptr<const boundary::SurfaceModel> surface;
  // Set: the mesh is one piece of a partitioned mesh and every process untangles its part
  // together (untangle_problem.hpp; hexes, boundary fixed); the limits are decided together.
  std::shared_ptr<const Distribution> distribution;
  // Method settings; unknown keys are errors. Defaults chosen by measurement (untangle.cpp).
  //   knupp:       beta (fraction of the mean |det|, default 0.1), exponent q (default 2),
  //                retries (beta / 4 each, default 2), patience (iterations without progress
  //                before an attempt ends, default 100)
  //   regularized: metric ("mean-ratio" | "condition", default mean-ratio), epsilon (default
  //                0.01), inner_iterations (L-BFGS iterations per delta, default 25), patience
  //                (rounds without progress, default 8), smooth_iterations (after untangling,
  //                default 100; 0 stops as soon as the mesh is untangled)
  // For auto, flat keys go to the methods that read them, or {"knupp": {...}, "regularized": {...}}.
  nlohmann::json settings = nlohmann::json::object();
};

// The untangling stage's report: its Summary (optimizer "untangle-<method>", status, reason,
// iterations, evaluations, seconds; initial.tangled and final.tangled count the tangled cells,
// quads along the reference normals), and what only untangling measures.
struct UntangleResult {
  Summary summary;
  std::string method;         // the method that untangled the mesh (or ran last)
  CornerCheck before, after;  // tangled cells, corners with determinant <= 0, smallest determinant / mean |det|
  int stuck_cells = 0;        // tangled cells with a corner no node movement can change
  int free_nodes = 0;
  // One Summary per method run (optimizer: the method; final.tangled: tangled cells after it).
  std::vector<Summary> stages;

  bool success() const { return summary.status == Status::kConverged; }
};

// The stage's outcome in words (the `status` of its JSON): untangled, already-untangled,
// impossible, stalled, iteration-limit, time-limit or interrupted.
std::string outcome(const UntangleResult& result);

// Untangles `mesh` in place. On success the mesh is untangled; otherwise it holds the best
// iterate reached (fewest tangled cells, then the largest smallest determinant).
template <int K>
UntangleResult untangle(mesh::CellMesh<K>& mesh, const UntangleOptions& options = {});

nlohmann::json to_json(const UntangleResult& result);

// The untangling stage under an optimizer name (registry.cpp: "untangle", "untangle-knupp",
// "untangle-regularized"): optimize() runs the stage alone for it, with its method (none for
// "untangle": the request's). Given a shape Problem, whose mesh is untangled, it has nothing to do.
class UntangleOptimizer final : public Optimizer {
 public:
  UntangleOptimizer(std::string name, std::optional<UntangleMethod> method) : name_(std::move(name)), method_(method) {}
  std::string name() const override { return name_; }
  const std::optional<UntangleMethod>& method() const { return method_; }
  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override;

 private:
  std::string name_;
  std::optional<UntangleMethod> method_;
};

}  // namespace hexshape::optimizers
