#pragma once
// The objectives that untangle a mesh, over every cell that has a free node (boundary nodes and
// nodes flagged `fixed` stay). alpha_k is the determinant of corner k's edge matrix A_k (the
// paper's Table I; for a quad, (e1 x e2) . n with n the cell's reference normal, below), and
// both objectives are averages over the C corners of the cells that can move:
//
//   Knupp (Knupp 2001, "Hexahedral and tetrahedral mesh untangling", Eng. Comput. 17):
//     F = (1/C) sum_k (u_k / beta)^q,   u_k = |alpha_k - beta| - (alpha_k - beta)
//   u_k is 0 once alpha_k >= beta and 2 (beta - alpha_k) below it, so F = 0 exactly when every
//   corner has alpha_k >= beta > 0. q = 1 is Knupp's function (convex in each node, since
//   alpha_k is linear in any one node's coordinates); q > 1 smooths the kink at alpha = beta.
//
//   Regularized (Escobar, Rodriguez, Montenegro, Montero, Gonzalez-Yuste 2003, "Simultaneous
//   untangling and smoothing of tetrahedral meshes", CMAME 192):
//     F = (1/C) sum_k mu_delta(A_k), alpha replaced by h(alpha) = (alpha + sqrt(alpha^2 + 4 delta^2)) / 2
//   in a shape metric: mean ratio mu = |A|^2 / (n h^(2/n)), or condition mu = (|A| |adj A| / (n h))^2
//   (n = 3; for quads n = 2 and |adj A| = |A|). h > 0 for every alpha when delta > 0, so F is
//   smooth and finite on tangled meshes; as delta -> 0 it tends to the metric itself, a barrier
//   at alpha = 0, so minimizing it with delta decreasing untangles and smooths at once.
//
// Quads: a quad's corner determinants are signed along a reference normal fixed at construction,
// not along the cell's own plane (a mirrored quad has positive determinants in its own plane).
// For a planar mesh it is the plane normal oriented by the mesh's total vector area (the way most
// of the mesh is oriented); otherwise, per cell, the sum of its corners' vertex areas (a node's
// vertex area: the vector areas of the cells around it).
//
// Evaluation runs over cells in parallel (OpenMP) without allocation; the gradient is gathered
// per node from per-cell contributions and sums are taken over fixed blocks, so results do not
// depend on the number of threads.
#include "boundary/surface_model.hpp"
#include "mesh/cell_mesh.hpp"
#include "optimizers/distribution.hpp"
#include "optimizers/objective.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>

namespace hexshape::optimizers {

enum class RegularizedMetric { kMeanRatio, kCondition };
std::string to_string(RegularizedMetric m);
RegularizedMetric parse_regularized_metric(const std::string& text);  // "mean-ratio" | "condition"

// Corner determinants of the whole mesh at an iterate.
struct CornerCheck {
  int tangled_cells = 0;     // cells with a corner determinant <= 0
  int negative_corners = 0;  // corners with determinant <= 0
  double min_determinant = 0;  // smallest corner determinant over all cells, divided by scale()
};

class UntangleProblem : public Objective {
 public:
  int num_variables() const override { return static_cast<int>(x0_.size()); }
  int num_free_nodes() const { return num_variables() / 3; }
  // Over all processes (distribution.hpp); num_free_nodes() on one.
  long total_free_nodes() const { return total_free_nodes_; }
  const Eigen::VectorXd& initial_point() const { return x0_; }
  // Mean |alpha| over the corners of the cells that can move, at the start (volume or area
  // scale); determinants, beta and delta are measured in this unit. (A per-cell unit, the mean
  // |alpha| around each cell, was tried: on perturbed and graded boxes it untangled as often,
  // more slowly, and left worse elements, since |alpha| of a tangled neighbourhood is a noisy size.)
  double scale() const { return scale_; }
  // Mean shortest edge at the free nodes: the length scale for first steps.
  double typical_edge() const { return typical_edge_; }
  // Corners with alpha <= 0 none of whose nodes can move, and the cells holding them: no node
  // movement can untangle these.
  int stuck_corners() const { return stuck_corners_; }
  int stuck_cells() const { return stuck_cells_; }
  virtual int num_cells() const = 0;

  // The objective to evaluate: Knupp's with beta (in units of scale()) and exponent q >= 1, or
  // the regularized metric with delta (in units of scale()).
  void set_knupp(double beta, double exponent);
  void set_regularized(RegularizedMetric metric, double delta);

  double value(const double* x) override;
  double value_and_gradient(const double* x, double* g) override;
  virtual CornerCheck check(const double* x) = 0;
  // The full point set at x (fixed nodes from the mesh).
  virtual Eigen::Matrix3Xd points_at(const double* x) const = 0;
  long evaluations() const { return evaluations_; }

 protected:
  enum class Kind { kKnupp, kRegularized };
  virtual double evaluate(const double* x, double* g) = 0;

  Kind kind_ = Kind::kKnupp;
  double beta_ = 0, exponent_ = 1, delta_ = 0;  // absolute units (scale() applied)
  RegularizedMetric metric_ = RegularizedMetric::kMeanRatio;
  Eigen::VectorXd x0_;
  double scale_ = 1.0, typical_edge_ = 1.0;
  int stuck_corners_ = 0, stuck_cells_ = 0;
  long evaluations_ = 0;
  long total_free_nodes_ = 0;
};

// With a surface (made from the same mesh), boundary nodes slide on it (node_map.hpp). With a
// distribution, `mesh` is one piece of a partitioned mesh and the problem is this process's part
// of the whole mesh's, as the shape Problem's (distribution.hpp): the variables are the free
// nodes it owns, F and the corner checks are over all processes (each counts its own cells), and
// the positions of the nodes it holds but does not own come from their owners once per
// evaluation; a quad piece's reference normals are the whole mesh's (its exact sums reduced, the
// vertex areas from their owners); every process must make the same calls.
template <int K>
std::unique_ptr<UntangleProblem> make_untangle_problem(const mesh::CellMesh<K>& mesh, int threads = 0,
                                                       std::shared_ptr<const boundary::SurfaceModel> surface = nullptr,
                                                       std::shared_ptr<const Distribution> distribution = nullptr);

// Cells with a corner determinant <= 0, quads measured along the reference normals above (so a
// mirrored quad counts as tangled, unlike metrics::quad_quality). With a distribution, `mesh` is
// a piece and the count is the whole mesh's (each process its own cells; every process calls it).
template <int K>
int count_tangled(const mesh::CellMesh<K>& mesh, std::shared_ptr<const Distribution> distribution = nullptr);

}  // namespace hexshape::optimizers
