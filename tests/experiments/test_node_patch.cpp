// Node patches and the objective on them: regular patches are optimal, the analytic gradient
// matches finite differences, random patches are untangled and reproducible, the minimizer
// finds the regular position again.
#include "experiments/node_patch.hpp"
#include "metrics/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::experiments {
namespace {

// Plain loops: GCC 12 warns spuriously on Eigen's AVX-512 reductions of dynamic vectors.
double max_abs(const Eigen::VectorXd& v) {
  double m = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) m = std::max(m, std::abs(v[i]));
  return m;
}

TEST(NodePatch, RegularPatchesHaveTheExpectedShape) {
  struct Expect {
    PatchKind kind;
    int nodes, cells, free;
  };
  for (const Expect e : {Expect{PatchKind::Quad1, 9, 4, 1}, Expect{PatchKind::Hex1, 27, 8, 1},
                         Expect{PatchKind::Quad2, 12, 6, 2}, Expect{PatchKind::Hex2, 36, 12, 2}}) {
    const NodePatch p = regular_patch(e.kind);
    EXPECT_EQ(p.points.cols(), e.nodes) << patch_kind_name(e.kind);
    EXPECT_EQ(p.cells(), e.cells) << patch_kind_name(e.kind);
    EXPECT_EQ(static_cast<int>(p.free_nodes.size()), e.free) << patch_kind_name(e.kind);
    EXPECT_EQ(parse_patch_kind(patch_kind_name(e.kind)), e.kind);
  }
  EXPECT_FALSE(parse_patch_kind("hex-3"));
}

TEST(NodePatch, RegularPatchIsTheMinimumForEveryMetric) {
  for (const auto& name : metrics::metric_names()) {
    const auto metric = metrics::make_metric(name);
    for (PatchKind kind : kAllPatchKinds) {
      const PatchObjective F(regular_patch(kind), *metric);
      Eigen::VectorXd g;
      EXPECT_NEAR(F.value_and_gradient(F.reference(), g), 0.0, 1e-13) << name << " " << patch_kind_name(kind);
      EXPECT_LT(max_abs(g), 1e-12) << name << " " << patch_kind_name(kind);
    }
  }
}

TEST(NodePatch, GradientMatchesFiniteDifferences) {
  mesh::SplitMix64 rng(5);
  for (const auto& name : metrics::metric_names()) {
    const auto metric = metrics::make_metric(name);
    for (PatchKind kind : kAllPatchKinds) {
      const PatchObjective F(random_patch(kind, 0.25, rng), *metric);
      Eigen::VectorXd x = F.reference();
      for (int i = 0; i < x.size(); ++i) x[i] += rng.uniform(-0.05, 0.05);
      Eigen::VectorXd g;
      const double f = F.value_and_gradient(x, g);
      ASSERT_TRUE(std::isfinite(f)) << name << " " << patch_kind_name(kind);
      for (int i = 0; i < x.size(); ++i) {
        const double h = 1e-6;
        Eigen::VectorXd xp = x, xm = x;
        xp[i] += h;
        xm[i] -= h;
        const double fd = (F.value(xp) - F.value(xm)) / (2 * h);
        EXPECT_NEAR(g[i], fd, 1e-6 * (1.0 + std::abs(fd))) << name << " " << patch_kind_name(kind) << " i=" << i;
      }
    }
  }
}

TEST(NodePatch, InfeasibleWhenACornerDeterminantIsNotPositive) {
  const auto metric = metrics::make_metric("condition");
  const PatchObjective F(regular_patch(PatchKind::Quad1), *metric);
  // The feasible region of the regular quad patch's centre is the open square |x| + |y| < 1.
  EXPECT_TRUE(std::isfinite(F.value(Eigen::Vector2d(0.45, 0.5))));
  EXPECT_FALSE(std::isfinite(F.value(Eigen::Vector2d(0.5, 0.5))));
  EXPECT_LE(F.min_determinant(Eigen::Vector2d(0.5, 0.5)), 0.0);
  EXPECT_FALSE(std::isfinite(F.value(Eigen::Vector2d(0.6, -0.6))));
}

TEST(NodePatch, RandomPatchesAreUntangledAndReproducible) {
  for (PatchKind kind : kAllPatchKinds) {
    mesh::SplitMix64 a(77), b(77);
    for (int t = 0; t < 5; ++t) {
      int draws = 0;
      const NodePatch p = random_patch(kind, 0.35, a, 1000, &draws);
      const NodePatch q = random_patch(kind, 0.35, b);
      EXPECT_GE(draws, 1);
      EXPECT_EQ(p.points, q.points);
      const auto metric = metrics::make_metric("condition");
      const PatchObjective F(p, *metric);
      EXPECT_GT(F.min_determinant(F.reference()), 0.0) << patch_kind_name(kind);
    }
  }
}

TEST(NodePatch, MinimizerReturnsToTheRegularPosition) {
  const auto metric = metrics::make_metric("condition");
  for (PatchKind kind : kAllPatchKinds) {
    const PatchObjective F(regular_patch(kind), *metric);
    Eigen::VectorXd x = F.reference();
    for (int i = 0; i < x.size(); ++i) x[i] += (i % 2 ? -0.2 : 0.15);
    const Minimum m = minimize(F, x);
    EXPECT_NEAR(m.value, 0.0, 1e-12) << patch_kind_name(kind);
    EXPECT_LT(max_abs(m.x - F.reference()), 1e-5) << patch_kind_name(kind);
  }
}

}  // namespace
}  // namespace hexshape::experiments
