// The untangling objectives: analytic gradients against central differences (Knupp with
// q = 1, 2, 3; regularized mean ratio and condition; hexes, planar quads in a tilted plane and a
// curved quad surface), thread-count independence, and the tangled count along reference normals.
#include "mesh/error.hpp"
#include "optimizers/untangle_problem.hpp"
#include "tests/optimizers/test_untangle_meshes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace hexshape::testing {
namespace {

using optimizers::RegularizedMetric;
using optimizers::UntangleProblem;

struct Objective {
  const char* name;
  std::function<void(UntangleProblem&)> set;
  bool kinked;  // Knupp q = 1: the gradient jumps where alpha = beta
};

std::vector<Objective> objectives() {
  return {
      {"knupp q=1", [](UntangleProblem& p) { p.set_knupp(0.5, 1.0); }, true},
      {"knupp q=2", [](UntangleProblem& p) { p.set_knupp(0.5, 2.0); }, false},
      {"knupp q=3", [](UntangleProblem& p) { p.set_knupp(0.2, 3.0); }, false},
      {"regularized mean ratio", [](UntangleProblem& p) { p.set_regularized(RegularizedMetric::kMeanRatio, 0.05); }, false},
      {"regularized condition", [](UntangleProblem& p) { p.set_regularized(RegularizedMetric::kCondition, 0.05); }, false},
  };
}

// Compares the analytic gradient with central differences at x. Where the one-sided
// differences disagree (a kink of Knupp's q = 1 function within the step), the component is
// skipped; there must be few of those.
void expect_gradient_matches(UntangleProblem& problem, const Eigen::VectorXd& x, const Objective& objective) {
  const int n = problem.num_variables();
  Eigen::VectorXd g(n);
  const double f = problem.value_and_gradient(x.data(), g.data());
  ASSERT_TRUE(std::isfinite(f)) << objective.name;
  ASSERT_GT(f, 0.0) << objective.name << ": the test point should be tangled enough for F > 0";
  const double h = 1e-6 * problem.typical_edge();
  const double scale = g.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  int skipped = 0;
  Eigen::VectorXd y = x;
  for (int i = 0; i < n; ++i) {
    y[i] = x[i] + h;
    const double plus = problem.value(y.data());
    y[i] = x[i] - h;
    const double minus = problem.value(y.data());
    y[i] = x[i];
    const double central = (plus - minus) / (2 * h);
    if (objective.kinked) {
      const double forward = (plus - f) / h, backward = (f - minus) / h;
      if (std::abs(forward - backward) > 1e-4 * scale) {
        ++skipped;
        continue;
      }
    }
    EXPECT_NEAR(g[i], central, 1e-5 * scale + 1e-6 * std::abs(central)) << objective.name << ", variable " << i;
  }
  EXPECT_LE(skipped, n / 20) << objective.name << ": too many components at a kink";
}

TEST(UntangleProblem, HexGradientsMatchFiniteDifferences) {
  const mesh::HexMesh m = tangled_box(4, 0.8, 3);
  for (const auto& objective : objectives()) {
    auto problem = optimizers::make_untangle_problem(m, 1);
    ASSERT_GT(problem->check(problem->initial_point().data()).tangled_cells, 0);
    objective.set(*problem);
    expect_gradient_matches(*problem, problem->initial_point(), objective);
  }
}

TEST(UntangleProblem, TiltedPlanarQuadGradientsMatchFiniteDifferences) {
  mesh::QuadMesh m = tangled_rectangle(5, 0.8, 5);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  m.points = (R * m.points).colwise() + Eigen::Vector3d(3, -1, 2);
  for (const auto& objective : objectives()) {
    auto problem = optimizers::make_untangle_problem(m, 1);
    ASSERT_GT(problem->check(problem->initial_point().data()).tangled_cells, 0);
    objective.set(*problem);
    expect_gradient_matches(*problem, problem->initial_point(), objective);
  }
}

TEST(UntangleProblem, CurvedQuadSurfaceGradientsMatchFiniteDifferences) {
  mesh::QuadMesh m = tangled_rectangle(5, 0.8, 9);
  for (int v = 0; v < m.num_points(); ++v)
    m.points(2, v) = 0.4 * (m.points(0, v) * m.points(0, v) + m.points(1, v) * m.points(1, v));
  for (const auto& objective : objectives()) {
    auto problem = optimizers::make_untangle_problem(m, 1);
    objective.set(*problem);
    expect_gradient_matches(*problem, problem->initial_point(), objective);
  }
}

TEST(UntangleProblem, ZeroKnuppObjectiveOnAnUntangledGrid) {
  const mesh::HexMesh m = mesh::structured_box(3, 3, 3);
  auto problem = optimizers::make_untangle_problem(m, 1);
  problem->set_knupp(0.5, 1.0);
  Eigen::VectorXd g(problem->num_variables());
  EXPECT_EQ(problem->value_and_gradient(problem->initial_point().data(), g.data()), 0.0);
  EXPECT_EQ(g.cwiseAbs().maxCoeff(), 0.0);
  // The regularized mean ratio of a perfect grid is 1 per corner, up to the regularization.
  problem->set_regularized(RegularizedMetric::kMeanRatio, 1e-6);
  EXPECT_NEAR(problem->value(problem->initial_point().data()), 1.0, 1e-9);
}

TEST(UntangleProblem, SameValueAndGradientForAnyThreadCount) {
  // Enough cells and free nodes for every parallel loop to run in parallel.
  const mesh::HexMesh m = tangled_box(14, 0.7, 11);
  auto one = optimizers::make_untangle_problem(m, 1);
  auto two = optimizers::make_untangle_problem(m, 2);
  const Eigen::VectorXd& x = one->initial_point();
  for (const auto& objective : objectives()) {
    objective.set(*one);
    objective.set(*two);
    Eigen::VectorXd g1(one->num_variables()), g2(two->num_variables());
    const double f1 = one->value_and_gradient(x.data(), g1.data());
    const double f2 = two->value_and_gradient(x.data(), g2.data());
    EXPECT_EQ(f1, f2) << objective.name;
    EXPECT_TRUE(g1 == g2) << objective.name;
  }
  const auto c1 = one->check(x.data()), c2 = two->check(x.data());
  EXPECT_EQ(c1.tangled_cells, c2.tangled_cells);
  EXPECT_EQ(c1.negative_corners, c2.negative_corners);
  EXPECT_EQ(c1.min_determinant, c2.min_determinant);
}

TEST(UntangleProblem, MirroredQuadCountsAsTangled) {
  // A mirrored quad has positive determinants in its own plane; along the mesh's orientation
  // it is inverted.
  mesh::QuadMesh m = mesh::structured_rectangle(3, 3);
  EXPECT_EQ(optimizers::count_tangled(m), 0);
  const int centre_cell = 4;
  auto& cell = m.cells[centre_cell];
  std::swap(cell[1], cell[3]);
  EXPECT_EQ(optimizers::count_tangled(m), 1);
}

TEST(UntangleProblem, StuckCornersAreFound) {
  auto problem = optimizers::make_untangle_problem(mirrored_boundary_box(), 1);
  EXPECT_EQ(problem->num_free_nodes(), 1);
  EXPECT_EQ(problem->stuck_cells(), 8);
  EXPECT_GT(problem->stuck_corners(), 0);
  auto crossed = optimizers::make_untangle_problem(crossed_boundary_quads(), 1);
  EXPECT_EQ(crossed->num_free_nodes(), 1);
  EXPECT_EQ(crossed->stuck_corners(), 0);
  EXPECT_GT(crossed->check(crossed->initial_point().data()).tangled_cells, 0);
}

TEST(UntangleProblem, RejectsBadParameters) {
  auto problem = optimizers::make_untangle_problem(tangled_box(3, 0.8, 1), 1);
  EXPECT_THROW(problem->set_knupp(0.0, 2.0), InputError);
  EXPECT_THROW(problem->set_knupp(0.1, 0.5), InputError);
  EXPECT_THROW(problem->set_regularized(RegularizedMetric::kMeanRatio, -1.0), InputError);
  EXPECT_THROW(optimizers::parse_regularized_metric("winslow"), InputError);
}

}  // namespace
}  // namespace hexshape::testing
