// Target matrices in the optimization problem (ProblemOptions::target_matrix): with `initial`
// a graded mesh is already optimal for every metric (F at its minimum, nothing moves), a
// perturbed boundary-layer grid is brought back close to its grading where the ideal target
// changes the grading, and reports still measure against the ideal.
#include "metrics/registry.hpp"
#include "optimizers/optimize.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

// A boundary-layer grid: nx x ny x nz hexes on [0,1]^2 x [0,1], layer thickness growing
// geometrically by `ratio` from the wall z = 0 (first layer 1/40 of the height for the defaults).
mesh::HexMesh graded_box(int nx = 5, int ny = 5, int nz = 8, double ratio = 1.6) {
  mesh::HexMesh m = mesh::structured_box(nx, ny, nz);
  const double total = (std::pow(ratio, nz) - 1) / (ratio - 1);
  for (int v = 0; v < m.num_points(); ++v) {
    const int k = v / ((nx + 1) * (ny + 1));
    m.points(2, v) = (std::pow(ratio, k) - 1) / (ratio - 1) / total;
  }
  return m;
}

mesh::QuadMesh graded_rectangle(int nx = 6, int ny = 8, double ratio = 1.6) {
  mesh::QuadMesh m = mesh::structured_rectangle(nx, ny);
  const double total = (std::pow(ratio, ny) - 1) / (ratio - 1);
  for (int v = 0; v < m.num_points(); ++v) m.points(1, v) = (std::pow(ratio, v / (nx + 1)) - 1) / (ratio - 1) / total;
  return m;
}

optimizers::OptimizeRequest converging(const std::string& metric, metrics::TargetKind target) {
  optimizers::OptimizeRequest r;
  r.metric = metric;
  r.optimizer = "lbfgs";
  r.problem.floor = 0.0;
  r.problem.cull = false;
  r.problem.threads = 1;
  r.problem.target_matrix = target;
  r.options.stop_at_target = false;
  return r;
}

// RMS over the interior nodes of |a - b| / h, h the shortest edge at the node in `reference`.
double relative_rms(const mesh::HexMesh& a, const mesh::HexMesh& b, const mesh::HexMesh& reference) {
  const mesh::Topology<8> t = mesh::build_topology(reference);
  const std::vector<std::uint8_t>& boundary = t.boundary_node;
  double sum = 0.0;
  int n = 0;
  for (int v = 0; v < reference.num_points(); ++v) {
    if (boundary[v]) continue;
    double h = INFINITY;
    for (int e = t.edge_offsets[v]; e < t.edge_offsets[v + 1]; ++e)
      h = std::min(h, (reference.points.col(t.edge_neighbors[e]) - reference.points.col(v)).norm());
    sum += (a.points.col(v) - b.points.col(v)).squaredNorm() / (h * h);
    ++n;
  }
  return std::sqrt(sum / n);
}

TEST(TargetMatrix, AGradedMeshIsOptimalAgainstItsInitialTarget) {
  const mesh::HexMesh graded = graded_box();
  const mesh::QuadMesh graded_quads = graded_rectangle();
  for (const std::string& metric : metrics::metric_names()) {
    SCOPED_TRACE(metric);
    optimizers::ProblemOptions o;
    o.floor = 0.0;
    o.cull = false;
    o.target_matrix = metrics::TargetKind::kInitial;
    const auto p = optimizers::make_problem(graded, metric, o);
    ASSERT_GT(p->num_variables(), 0);
    std::vector<double> g(p->num_variables());
    // Every corner has T orthogonal with det 1, where every built-in mu is 1: F = 0.
    EXPECT_NEAR(p->value_and_gradient(p->initial_point().data(), g.data()), 0.0, 1e-12);
    for (double gi : g) EXPECT_LT(std::abs(gi), 1e-9);
    // Against the ideal the same mesh is far from optimal (except for the scaled-Jacobian
    // metric, to which every box corner is already optimal).
    optimizers::ProblemOptions ideal = o;
    ideal.target_matrix = metrics::TargetKind::kIdeal;
    const double f_ideal = optimizers::make_problem(graded, metric, ideal)->value(p->initial_point().data());
    if (metric == "scaled-jacobian") EXPECT_NEAR(f_ideal, 0.0, 1e-12);
    else EXPECT_GT(f_ideal, 0.05);

    mesh::HexMesh m = graded;
    const optimizers::OptimizeResult r = optimizers::optimize(m, converging(metric, metrics::TargetKind::kInitial));
    EXPECT_LT((m.points - graded.points).cwiseAbs().maxCoeff(), 1e-9);
    // Reports measure against the ideal: the stretched cells' kappa/3 (6.6) is far above 1.
    EXPECT_GT(r.after.condition.max, 5.0);
    EXPECT_EQ(r.after.condition.max, metrics::summarize(m).condition.max);

    mesh::QuadMesh q = graded_quads;
    const optimizers::OptimizeResult rq = optimizers::optimize(q, converging(metric, metrics::TargetKind::kInitial));
    EXPECT_LT((q.points - graded_quads.points).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_GT(rq.after.condition.max, 3.0);
  }
}

TEST(TargetMatrix, APerturbedBoundaryLayerIsRestoredWithInitialAndRegradedWithIdeal) {
  const mesh::HexMesh graded = graded_box();
  mesh::HexMesh perturbed = graded;
  mesh::PerturbOptions po;
  po.amplitude = 0.15;
  po.seed = 7;
  mesh::perturb_free_nodes(perturbed, po);
  const double start = relative_rms(perturbed, graded, graded);
  ASSERT_GT(start, 0.05);
  for (const std::string& metric : {std::string("condition"), std::string("mean-ratio")}) {
    SCOPED_TRACE(metric);
    mesh::HexMesh initial = perturbed, ideal = perturbed;
    const auto ri = optimizers::optimize(initial, converging(metric, metrics::TargetKind::kInitial));
    const auto rd = optimizers::optimize(ideal, converging(metric, metrics::TargetKind::kIdeal));
    ASSERT_EQ(ri.after.tangled, 0);
    ASSERT_EQ(rd.after.tangled, 0);
    const double back = relative_rms(initial, graded, graded), regraded = relative_rms(ideal, graded, graded);
    std::printf("%s: perturbation %.4f, after initial %.4f, after ideal %.4f (rms distance / shortest edge)\n",
                metric.c_str(), start, back, regraded);
    EXPECT_LT(back, 0.5 * start);
    EXPECT_GT(regraded, 3.0 * start);
  }
}

TEST(TargetMatrix, CullingAndTheFloorReferToTheTarget) {
  // The graded mesh is above p = 2 everywhere against the ideal but at 1 against itself: with
  // culling nothing is free, so the problem has no variables.
  optimizers::ProblemOptions o;
  o.target_matrix = metrics::TargetKind::kInitial;
  EXPECT_EQ(optimizers::make_problem(graded_box(), "condition", o)->num_variables(), 0);
  o.target_matrix = metrics::TargetKind::kIdeal;
  EXPECT_GT(optimizers::make_problem(graded_box(), "condition", o)->num_variables(), 0);
}

}  // namespace
}  // namespace hexshape::testing
