#pragma once
// Small node patches whose interior ("free") nodes move while all other nodes stay fixed, and the
// paper's objective on them (Section 3):
//   F(x) = 1/(K N) sum_n sum_k mu(T_nk) - 1,   K = 4 corners (quads) or 8 (hexes), N cells,
// with mu any registry metric (for `condition`, mu = (kappa/2)^2 on quads, (kappa/3)^2 on hexes),
// as a function of the free nodes' coordinates x. F = +infinity when some corner determinant is
// <= 0 (the point is infeasible); the minimum over all patches is 0, at a patch of squares/cubes.
//
// The four patch kinds of the convexity study:
//   quad-1  3x3 nodes, 4 quads, the centre free (the paper's Figs. 2-3; domain 2D)
//   hex-1   3x3x3 nodes, 8 hexes, the centre free (domain 3D)
//   quad-2  4x3 nodes, 6 quads, two adjacent interior nodes free (domain 4D)
//   hex-2   4x3x3 nodes, 12 hexes, two adjacent interior nodes free (domain 6D)
// Regular patches have unit spacing and are centred at the origin.
#include "mesh/generators.hpp"
#include "metrics/shape_metric.hpp"

#include <Eigen/Core>

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hexshape::experiments {

enum class PatchKind { Quad1, Hex1, Quad2, Hex2 };

std::string_view patch_kind_name(PatchKind kind);
std::optional<PatchKind> parse_patch_kind(std::string_view name);
inline constexpr PatchKind kAllPatchKinds[] = {PatchKind::Quad1, PatchKind::Hex1, PatchKind::Quad2, PatchKind::Hex2};

struct NodePatch {
  PatchKind kind = PatchKind::Quad1;
  int dim = 2;                // 2: quads in the z = 0 plane; 3: hexes
  Eigen::Matrix3Xd points;    // all nodes; the free ones hold a reference position
  std::vector<std::array<int, 4>> quads;  // counter-clockwise
  std::vector<std::array<int, 8>> hexes;  // VTK order
  std::vector<int> free_nodes;

  bool is_hex() const { return dim == 3; }
  int cells() const { return is_hex() ? static_cast<int>(hexes.size()) : static_cast<int>(quads.size()); }
  int dimension() const { return dim * static_cast<int>(free_nodes.size()); }  // free coordinates
  std::vector<int> fixed_nodes() const;
};

NodePatch regular_patch(PatchKind kind);

// The regular patch with every fixed node moved by a uniform offset in [-a, a] per coordinate
// (in the plane for quads). A draw is kept when the free nodes at their regular positions, or
// at the mean of their fixed neighbours, give an untangled patch; otherwise it is redrawn (up to
// max_draws times; throws std::runtime_error if none is kept). `draws` receives the count used.
NodePatch random_patch(PatchKind kind, double amplitude, mesh::SplitMix64& rng, int max_draws = 1000,
                       int* draws = nullptr);

// The objective F on a patch for one metric. Thread-safe (const, no shared scratch).
class PatchObjective {
 public:
  PatchObjective(NodePatch patch, const metrics::ShapeMetric& metric);

  const NodePatch& patch() const { return patch_; }
  const metrics::ShapeMetric& metric() const { return metric_; }
  int dimension() const { return patch_.dimension(); }
  // The free nodes' coordinates as stored in the patch.
  Eigen::VectorXd reference() const;
  // All node positions with the free nodes placed at x.
  Eigen::Matrix3Xd points_at(const Eigen::VectorXd& x) const;

  double value(const Eigen::VectorXd& x) const;
  // F and dF/dx (gradient unspecified when F is infinite).
  double value_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const;
  // The smallest corner determinant over the patch (<= 0: infeasible).
  double min_determinant(const Eigen::VectorXd& x) const;

 private:
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const;

  NodePatch patch_;
  const metrics::ShapeMetric& metric_;
};

// A smooth function that is +infinity outside its domain, with its gradient when asked.
using SmoothFunction = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd* gradient)>;

struct MinimizeOptions {
  int max_iterations = 500;
  double gradient_tolerance = 1e-11;  // stop when max |dF/dx_i| is below
  double max_step = 0.25;             // longest trial step (keeps line searches inside the domain)
};

struct Minimum {
  Eigen::VectorXd x;
  double value = 0;
  double gradient_norm = 0;  // max |dF/dx_i| at x
  int iterations = 0;
};

// BFGS with a backtracking (Armijo) line search that treats +infinity as "too far"; starts from
// a point where f is finite and stays where f is finite. A local minimizer: the dense-BFGS
// configuration of optimizers::Solve (optimizers/minimizer.hpp).
Minimum minimize(const SmoothFunction& f, Eigen::VectorXd start, const MinimizeOptions& options = {});
Minimum minimize(const PatchObjective& objective, Eigen::VectorXd start, const MinimizeOptions& options = {});

}  // namespace hexshape::experiments
