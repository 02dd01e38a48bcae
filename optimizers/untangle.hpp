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
// A mesh that cannot be untangled ends with status `impossible` (a corner with alpha <= 0 has no
// free node: known before any iteration) or `stalled` (the methods stop decreasing their
// objective with tangled cells left); every run is bounded by iteration and time limits.
#include "mesh/cell_mesh.hpp"
#include "optimizers/untangle_problem.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <limits>
#include <string>
#include <vector>

namespace hexshape::optimizers {

enum class UntangleMethod { kAuto, kKnupp, kRegularized };
std::string to_string(UntangleMethod m);
UntangleMethod parse_untangle_method(const std::string& text);  // "auto" | "knupp" | "regularized"

enum class UntangleStatus {
  kUntangled,         // no corner determinant <= 0 any more
  kAlreadyUntangled,  // nothing to do
  kImpossible,        // a tangled corner has no free node
  kStalled,           // the objective stopped decreasing with tangled cells left
  kIterationLimit,
  kTimeLimit,
  kInterrupted,
};
std::string to_string(UntangleStatus s);

struct UntangleOptions {
  UntangleMethod method = UntangleMethod::kAuto;
  double time_limit = std::numeric_limits<double>::infinity();  // wall seconds
  int max_iterations = 5000;  // L-BFGS iterations over all stages
  const std::atomic<bool>* interrupt = nullptr;
  bool progress = false;  // one line per stage on stderr
  int threads = 0;        // 0: OpenMP's default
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

// One method's run inside untangle().
struct UntangleStage {
  std::string method;
  UntangleStatus status = UntangleStatus::kStalled;
  int iterations = 0;
  long evaluations = 0;
  double seconds = 0;
  int tangled_after = 0;
};

struct UntangleResult {
  UntangleStatus status = UntangleStatus::kStalled;
  std::string method;  // the method that untangled the mesh (or ran last)
  std::string reason;  // one line
  int initial_tangled = 0, final_tangled = 0;  // cells (quads along the reference normals)
  int initial_negative_corners = 0, final_negative_corners = 0;
  double initial_min_determinant = 0, final_min_determinant = 0;  // relative to the mean |det|
  int stuck_cells = 0;  // tangled cells with a corner no node movement can change
  int free_nodes = 0;
  int iterations = 0;
  long evaluations = 0;
  double wall_seconds = 0;
  std::vector<UntangleStage> stages;

  bool success() const {
    return status == UntangleStatus::kUntangled || status == UntangleStatus::kAlreadyUntangled;
  }
};

// Untangles `mesh` in place. On success the mesh is untangled; otherwise it holds the best
// iterate reached (fewest tangled cells, then the largest smallest determinant).
template <int K>
UntangleResult untangle(mesh::CellMesh<K>& mesh, const UntangleOptions& options = {});

nlohmann::json to_json(const UntangleResult& result);

// The optimizer names of the untangling methods ("untangle", "untangle-knupp",
// "untangle-regularized"; registry.cpp) and the method each stands for.
bool is_untangle_optimizer(const std::string& name);
UntangleMethod untangle_method_of(const std::string& name);

}  // namespace hexshape::optimizers
