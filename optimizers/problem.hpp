#pragma once
// The optimization problem of the paper's Sections 3-4: minimize
//   F(x) = (1/N) sum_{n in E} c_n(x) - 1
// over the coordinates x of the free nodes, subject to no corner determinant <= 0, where E is
// the (culled) element list, N = |E| and c_n the element's contribution built from the shape
// metric's corner distortions mu_k (K corners):
//   worst-corner measure: c_n = (1/K) sum_k max(mu_k, floor)   (floor per corner)
//   RMS-corner measure:   c_n = max((1/K) sum_k mu_k, floor)   (floor per element, the paper's
//                                                               "kappa^2(element) < floor")
// With the condition metric and floor 0 this is exactly the paper's F = (1/N) sum 1/f_n - 1.
//
// The element condition number that drives the target p, the floor and culling is either the
// worst corner kappa/n (Verdict's hex condition; the default, because "the worst condition number
// is below p" then holds at every corner) or the RMS over corners, sqrt(1/f_n).
//
// Culling (paper, Section 4; culling.hpp): the free nodes are the non-boundary, non-fixed nodes
// of the elements whose condition is >= p, and E holds every element with a free node. Without
// culling E is the whole mesh and every free node of the mesh moves. value() is +infinity exactly when an
// element of E is tangled.
//
// Evaluation is parallel over elements (OpenMP) and allocation-free; the gradient is gathered
// per node from per-element contributions, and sums are taken over fixed blocks, so results are
// bit-identical for any thread count.
#include "boundary/surface_model.hpp"
#include "mesh/cell_mesh.hpp"
#include "mesh/topology.hpp"
#include "metrics/element_objective.hpp"
#include "metrics/quality.hpp"
#include "optimizers/distribution.hpp"
#include "optimizers/node_colouring.hpp"
#include "optimizers/node_map.hpp"

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hexshape::optimizers {

enum class ElementMeasure { kWorstCorner, kRmsCorner };
enum class GradientMode { kAnalytic, kNumerical };

std::string to_string(ElementMeasure m);
ElementMeasure parse_element_measure(const std::string& text);  // "worst" | "rms"
std::string to_string(GradientMode m);
GradientMode parse_gradient_mode(const std::string& text);  // "analytic" | "numerical"

struct ProblemOptions {
  double p = 2.0;  // target on the element condition number (kappa/n scale)
  // Floor on the metric's distortion mu. Unset: the metric's default floor
  // (ShapeMetric::default_floor: p^2 for the condition metric, the paper's floor = p^2 on
  // (kappa/n)^2; none for the other metrics, whose mu is on another scale).
  std::optional<double> floor;
  bool cull = true;
  ElementMeasure measure = ElementMeasure::kWorstCorner;
  GradientMode gradient = GradientMode::kAnalytic;
  // Central-difference step of the numerical gradient, relative to the node's shortest edge.
  double fd_step = 1e-6;
  int threads = 0;  // 0: OpenMP's default
  // Set: boundary nodes slide on this surface (made from the same mesh; node_map.hpp), except
  // its corners and fixed nodes. Unset: the boundary is fixed.
  std::shared_ptr<const boundary::SurfaceModel> surface;
  // The corners' target matrices (metrics/corner_target.hpp). initial: each corner is measured
  // against its cell's shape in the mesh the problem is built from (after untangling), and p,
  // the floor and culling refer to kappa(T)/n; reports and the stop at p stay against the ideal.
  metrics::TargetKind target_matrix = metrics::TargetKind::kIdeal;
  // Set: the mesh is one piece of a partitioned mesh and F, its gradient and the quality are
  // those of the whole mesh (distribution.hpp); every process must then make the same calls.
  // A sliding boundary is not available then; of the node-local queries only colour passes
  // with an exchange per colour (worst-cg's presmoothing) are right.
  std::shared_ptr<const Distribution> distribution;
  // Set: node_colours() comes from this cache, which the run's other colour passes share (the
  // scaled-Jacobian polish: SjPolishOptions::colours); unset: the problem keeps its own.
  std::shared_ptr<NodeColourCache> colours;
};

// Quality of the whole mesh at an iterate (all elements, not only E).
struct IterateQuality {
  double mean_condition = 0;  // mean element condition (by the problem's measure), untangled only
  double max_condition = 0;   // max element condition (by the problem's measure)
  double max_worst_corner = 0;
  double max_rms_corner = 0;
  double mean_worst_corner = 0;
  double mean_rms_corner = 0;
  double min_scaled_jacobian = 0;
  int tangled = 0;
  int above_target = 0;  // elements whose condition is >= p
};

class NodeNeighbourhood;

class Problem {
 public:
  virtual ~Problem();

  int num_variables() const { return 3 * free_.size(); }
  // Over all processes of a distributed problem (num_variables() on one process).
  long total_variables() const { return total_variables_; }
  long total_active_cells() const { return total_active_cells_; }  // |E| over all processes
  // The reductions over the processes sharing the variables (the identity on one process).
  const Reduction& reduction() const {
    return options_.distribution ? static_cast<const Reduction&>(*options_.distribution->group) : Reduction::local();
  }
  int num_free_nodes() const { return free_.size(); }
  const mesh::FreeNodes& free_nodes() const { return free_; }
  const Eigen::VectorXd& initial_point() const { return x0_; }
  const ProblemOptions& options() const { return options_; }
  double floor() const { return floor_; }
  double target() const { return options_.p; }

  // The largest corner distortion mu over E at x (+infinity when tangled).
  virtual double max_distortion(const double* x) const = 0;
  // Mean shortest edge at the free nodes: the length scale for initial steps.
  double typical_edge() const { return typical_edge_; }
  const metrics::ShapeMetric& metric() const { return *metric_; }
  virtual int num_cells() const = 0;         // all cells of the mesh
  virtual int num_active_cells() const = 0;  // |E|
  virtual int corners_per_cell() const = 0;
  // The cells of E, in increasing order.
  virtual const std::vector<int>& active_cells() const = 0;

  // F(x); +infinity when an element that can move is tangled.
  double value(const double* x) { return value(x, {}); }
  // F(x) and dF/dx (analytic or numerical per the options); g has num_variables() entries.
  double value_and_gradient(const double* x, double* g) { return value_and_gradient(x, g, {}); }
  // The same with every floored corner distortion (element value in RMS mode) raised to a power
  // before summing: c_n = (1/K) sum_k (max(mu_k, floor) / scale)^exponent. Exponent 1, scale 1
  // is the paper's objective above; larger exponents weigh the worst corners more (an L^q norm
  // that tends to the max). worst-cg's stages are Objectives with their own power over this.
  double value(const double* x, metrics::Power power);
  double value_and_gradient(const double* x, double* g, metrics::Power power);
  bool feasible(const double* x) { return value(x) < std::numeric_limits<double>::infinity(); }

  // The mesh's quality at x (all cells, not only E), for the monitor: from the statistics of a
  // gradient evaluation at x when there was one (they come with it), else from assessment(x).
  IterateQuality quality(const double* x);
  // The one assessment of the whole mesh at x (metrics::QualityAssessment: every cell, the
  // summary): the cells of E are measured again (one pass, metrics::update_cell_qualities), the
  // others keep the qualities the problem was built with; asked again at the same x it is not
  // recomputed. Valid until the next call with another x.
  const metrics::QualityAssessment& assessment(const double* x);
  // assessment(x), moved out: the problem's last use (nothing may be asked of it afterwards).
  metrics::QualityAssessment release_assessment(const double* x);
  // The iterate statistics of assessment(x) (the same cells; not those of a gradient evaluation,
  // which may differ in the last bits): the monitor's first and last rows, so that the Summary's
  // initial and final quality are the before/after assessments'.
  IterateQuality assessed_quality(const double* x);

  long evaluations() const { return evaluations_; }
  long gradient_evaluations() const { return gradient_evaluations_; }

  // What node-by-node methods (laplace, smart-laplace, worst-cg's presmoothing) see: edge
  // neighbours, positions and the element condition around each free node (node_neighbourhood.hpp).
  // Distributed, the nodes other processes own are where the last exchange put them
  // (exchange_positions): only a pass over node colours with an exchange after each colour
  // (worst-cg's presmoothing) sees the single process's positions.
  virtual const NodeNeighbourhood& neighbourhood() const = 0;
  // The colours of the problem's mesh nodes (node_colouring.hpp), computed at the first call
  // (ProblemOptions::colours); distributed, the same global colouring on every process (every
  // process must make the first call).
  virtual const NodeColours& node_colours() const = 0;
  // Distributed: the positions at x of the nodes this process owns go to the processes that
  // hold them, and theirs come here (one halo exchange); nothing on one process.
  virtual void exchange_positions(const double* x) = 0;

  // The full point set at x (fixed nodes from the mesh).
  Eigen::Matrix3Xd points_at(const double* x) const;

 protected:
  virtual double evaluate(const double* x, double* g, metrics::Power power) = 0;
  virtual void numerical_gradient(const double* x, double* g, metrics::Power power) = 0;
  // The statistics of the last gradient evaluation when it was at x and feasible, else null.
  virtual const IterateQuality* fused_quality(const double* x) const = 0;
  // Measures the cells of E at x into assessment_.cells and their statistics into
  // assessed_quality_.
  virtual void assess(const double* x) = 0;

  ProblemOptions options_;
  std::unique_ptr<metrics::ShapeMetric> metric_;
  double floor_ = 0;
  double typical_edge_ = 1.0;
  mesh::FreeNodes free_;
  Eigen::VectorXd x0_;
  Eigen::Matrix3Xd points_;  // the mesh's points; free columns overwritten at each evaluation
  NodeMap node_map_;         // variables -> positions (sliding boundary nodes projected)
  long evaluations_ = 0, gradient_evaluations_ = 0;
  metrics::QualityAssessment assessment_;
  IterateQuality assessed_quality_;
  int used_nodes_ = 0;  // nodes used by some cell, for the summary
  void mark_assessed(const double* x);  // assessment_ now holds the mesh at x
  long total_variables_ = 0, total_active_cells_ = 0;
  // One copy of an iterate answers both "were the statistics of the last gradient evaluation
  // taken at x" (fused_at_held_) and "is assessment_ the mesh at x" (assessed_at_held_): a
  // second copy would be 24 bytes per free node more at the peak (23 MB at 100^3). When one of
  // them moves to another x the other's answer is dropped (asked again, it is recomputed).
  bool holds(const double* x) const;  // held_x_ is x
  void hold(const double* x);         // held_x_ becomes x (both flags cleared when it was another)
  bool fused_at_held_ = false;

 private:
  void assess_at(const double* x);  // assess(x) unless assessment_ is the mesh at x

  std::vector<double> held_x_;
  bool assessed_ = false;
  bool assessed_at_start_ = false;  // assessment_ holds the mesh at x0_
  bool assessed_at_held_ = false;   // assessment_ holds the mesh at held_x_
  bool summary_valid_ = false;      // assessment_.summary is that of the assessed x
};

// Builds the problem for a mesh and a metric (by registry name). Throws InputError when an
// element that can move is tangled (untangle first). A mesh already below the target after
// culling gives a problem with no variables. `qualities`: the mesh's cell qualities when the
// caller has assessed it (metrics::assess), so that they are not computed again; the problem
// keeps them (its assessment), so a caller that needs them no more moves them in.
template <int K>
std::unique_ptr<Problem> make_problem(const mesh::CellMesh<K>& mesh, const std::string& metric,
                                      const ProblemOptions& options,
                                      std::optional<std::vector<metrics::ElementQuality>> qualities = std::nullopt);

}  // namespace hexshape::optimizers
