// --boundary slide: boundary nodes move on the input's boundary surface (node_map.hpp). Every
// iterate keeps them on their own face or feature curve, corners stay, the objective's gradient
// is the derivative of F(positions(x)), nothing tangles, and a mesh a fixed boundary cannot
// untangle is untangled.
#include "boundary/surface_model.hpp"
#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/untangle_problem.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <random>

namespace hexshape::testing {
namespace {

using boundary::NodeKind;
using boundary::SurfaceModel;

// An n^3 unit box whose interior nodes move by up to `amplitude` h and whose boundary nodes move
// within their faces (surface nodes) or along their edges (feature nodes): the same surface.
mesh::HexMesh box_moved_on_its_surface(int n, double amplitude, std::uint64_t seed) {
  mesh::HexMesh m = perturbed_box(n, amplitude, seed);
  const SurfaceModel model(m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude / n, amplitude / n);
  for (int v = 0; v < m.num_points(); ++v) {
    const NodeKind k = model.kind(v);
    if (k != NodeKind::kSurface && k != NodeKind::kFeature) continue;
    for (int d = 0; d < 3; ++d) {
      const double x = m.points(d, v);
      if (x > 1e-12 && x < 1 - 1e-12) m.points(d, v) += u(rng);  // coordinates not pinned by a face
    }
  }
  return m;
}

std::shared_ptr<const SurfaceModel> surface_of(const mesh::HexMesh& m) { return std::make_shared<const SurfaceModel>(m); }

bool on_unit_box(const Eigen::Vector3d& p) {
  int on = 0;
  for (int d = 0; d < 3; ++d) {
    if (p[d] < -1e-12 || p[d] > 1 + 1e-12) return false;
    on += std::abs(p[d]) < 1e-12 || std::abs(p[d] - 1) < 1e-12;
  }
  return on > 0;
}

TEST(BoundarySlide, RestoresTheGridWithTheBoundaryOnItsFacesAndCornersKept) {
  const mesh::HexMesh input = box_moved_on_its_surface(4, 0.3, 3);
  const SurfaceModel model(input);
  optimizers::OptimizeRequest request;
  request.optimizer = "worst-cg";
  request.problem.floor = 0.0;
  request.problem.cull = false;
  request.problem.p = 1.0001;
  request.problem.threads = 1;
  request.options.stop_at_target = false;

  mesh::HexMesh fixed = input;
  const optimizers::OptimizeResult f = optimizers::optimize(fixed, request);
  request.boundary = optimizers::BoundaryMode::kSlide;
  mesh::HexMesh slid = input;
  const optimizers::OptimizeResult s = optimizers::optimize(slid, request);

  EXPECT_EQ(s.after.tangled, 0);
  EXPECT_LT(s.after.condition.max, 1.01) << "the optimum with a sliding boundary is the uniform grid";
  EXPECT_LT(s.after.condition.max, f.after.condition.max - 0.05) << "sliding did not help";
  ASSERT_TRUE(s.boundary.has_value());
  EXPECT_EQ(s.boundary->corners, 8);
  EXPECT_EQ(s.boundary->patches, 6);
  EXPECT_EQ(s.boundary->curves, 12);
  EXPECT_LT(s.boundary->deviation.max, 1e-12);
  EXPECT_FALSE(f.boundary.has_value());
  for (int v = 0; v < slid.num_points(); ++v) {
    switch (model.kind(v)) {
      case NodeKind::kInterior: break;
      case NodeKind::kCorner: EXPECT_EQ(slid.points.col(v), input.points.col(v)) << "corner " << v; break;
      case NodeKind::kSurface:
      case NodeKind::kFeature:
        EXPECT_TRUE(on_unit_box(slid.points.col(v))) << "node " << v << " left the surface";
        EXPECT_LT((model.project(v, slid.points.col(v)) - slid.points.col(v)).norm(), 1e-12) << "node " << v << " left its face or curve";
        break;
    }
  }
}

TEST(BoundarySlide, GradientIsTheDerivativeOfTheSlidingObjective) {
  const mesh::HexMesh m = box_moved_on_its_surface(3, 0.3, 5);
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = 1;
  o.surface = surface_of(m);
  auto problem = optimizers::make_problem(m, "condition", o);
  const Eigen::VectorXd x = problem->initial_point();
  Eigen::VectorXd g(x.size());
  problem->value_and_gradient(x.data(), g.data());
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd d(x.size());
    for (auto& v : d) v = normal(rng);
    const double h = 1e-6;
    const Eigen::VectorXd xp = x + h * d, xm = x - h * d;
    const double fd = (problem->value(xp.data()) - problem->value(xm.data())) / (2 * h);
    EXPECT_NEAR(g.dot(d), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "direction " << trial;
  }
}

TEST(BoundarySlide, NoOptimizerAcceptsATangledIterate) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const mesh::HexMesh m = box_moved_on_its_surface(4, 0.3, seed);
    ASSERT_EQ(optimizers::count_tangled(m), 0) << "seed " << seed;
    for (const auto& entry : optimizers::optimizer_entries()) {
      if (entry.value.may_tangle || entry.value.untangles_only) continue;
      const std::string name = entry.name == "nlopt:" ? "nlopt:LD_LBFGS" : entry.name;
      optimizers::ProblemOptions o;
      o.threads = 1;
      o.cull = false;
      o.floor = 0.0;
      o.p = 1.0001;
      o.surface = surface_of(m);
      auto problem = optimizers::make_problem(m, "condition", o);
      int tangled = 0, records = 0;
      optimizers::OptimizerOptions options;
      options.max_iterations = 40;
      options.on_iterate = [&](const double* x) {
        ++records;
        tangled += problem->quality(x).tangled > 0;
      };
      Eigen::VectorXd x = problem->initial_point();
      optimizers::make_optimizer(name)->minimize(*problem, x, options);
      EXPECT_EQ(tangled, 0) << name << " seed " << seed;
      EXPECT_GT(records, 0) << name;
      EXPECT_EQ(problem->quality(x.data()).tangled, 0) << name << " seed " << seed;
    }
  }
}

// A one-cell-thick slab: every node is on the boundary, so with the boundary fixed nothing can
// move. A top-face node dragged across its neighbour (in the top plane) tangles the cells around
// it; sliding it back along the top face untangles them.
TEST(BoundarySlide, UntanglesWhatAFixedBoundaryCannot) {
  mesh::HexMesh slab = mesh::structured_box(3, 3, 1);
  const int node = 1 + 4 * 1 + 16;  // (1, 1) on the top face z = 1
  slab.points(0, node) += 0.45;     // past its neighbour at x = 2/3
  ASSERT_GT(optimizers::count_tangled(slab), 0);
  optimizers::OptimizeRequest request;
  request.optimizer = "worst-cg";
  request.problem.threads = 1;

  mesh::HexMesh fixed = slab;
  const optimizers::OptimizeResult f = optimizers::optimize(fixed, request);
  EXPECT_TRUE(f.untangle_failed());

  request.boundary = optimizers::BoundaryMode::kSlide;
  mesh::HexMesh slid = slab;
  const optimizers::OptimizeResult s = optimizers::optimize(slid, request);
  EXPECT_FALSE(s.untangle_failed()) << s.summary.reason;
  EXPECT_EQ(s.after.tangled, 0);
  EXPECT_NEAR(slid.points(2, node), 1.0, 1e-12) << "the node left the top face";
  EXPECT_EQ(s.boundary->released_nodes, 0) << "sliding alone untangles it";
  EXPECT_LT(s.boundary->deviation.max, 1e-12);
}

// A dent under a fixed interior: the top-face node (2, 2, 4) of a 4^3 box pushed 1.5 cells down,
// every interior node fixed. The four hexes around the node are tangled and the faces around it
// crease by 56 degrees, but those creases are the fold's (SurfaceModel: no edge of a tangled hex
// is a feature), so the node is no corner: it slides back up the dent and nothing has to leave
// the surface. (With the creases taken as features it was a pinned corner, its hexes stuck, and
// their nodes had to be released off the surface.)
TEST(BoundarySlide, ADentedFaceNodeSlidesOutOfTheFoldWithoutLeavingTheSurface) {
  mesh::HexMesh box = mesh::structured_box(4, 4, 4);
  const int pushed = 2 + 5 * (2 + 5 * 4);
  box.points(2, pushed) -= 1.5 * 0.25;
  ASSERT_EQ(optimizers::count_tangled(box), 4);
  const SurfaceModel model(box);
  box.fixed.assign(box.num_points(), 0);
  for (int v = 0; v < box.num_points(); ++v) box.fixed[v] = model.kind(v) == NodeKind::kInterior;
  optimizers::OptimizeRequest request;
  request.optimizer = "worst-cg";
  request.problem.threads = 1;
  request.boundary = optimizers::BoundaryMode::kSlide;
  mesh::HexMesh slid = box;
  const optimizers::OptimizeResult s = optimizers::optimize(slid, request);
  ASSERT_FALSE(s.untangle_failed()) << s.summary.reason;
  EXPECT_EQ(s.after.tangled, 0);
  ASSERT_TRUE(s.boundary.has_value());
  EXPECT_EQ(s.boundary->released_nodes, 0);
  EXPECT_EQ(s.untangle->stuck_cells, 0);
  for (int v = 0; v < box.num_points(); ++v)
    if (model.kind(v) != NodeKind::kInterior) EXPECT_LT(model.distance_to_surface(slid.points.col(v)), 1e-12) << "node " << v << " left the surface";
  EXPECT_GT(slid.points(2, pushed), 0.75) << "the node did not slide out of the fold";
}

// The real-mesh study untangles a mesh once and starts every optimizer from it
// (OptimizeRequest::start): that is the same run as untangling inside optimize.
TEST(BoundarySlide, AnUntangledStartGivesTheSameResultAsUntanglingInOptimize) {
  mesh::HexMesh slab = mesh::structured_box(3, 3, 1);
  const int node = 1 + 4 * 1 + 16;
  slab.points(0, node) += 0.45;
  optimizers::OptimizeRequest request;
  request.optimizer = "worst-cg";
  request.problem.threads = 1;
  request.boundary = optimizers::BoundaryMode::kSlide;
  request.polish_scaled_jacobian = true;
  mesh::HexMesh direct = slab;
  const optimizers::OptimizeResult d = optimizers::optimize(direct, request);
  ASSERT_FALSE(d.untangle_failed()) << d.summary.reason;

  const mesh::HexMesh original = slab;
  auto start = std::make_shared<const optimizers::UntangledStart>(optimizers::untangle_start(slab, request));
  ASSERT_TRUE(start->untangle.has_value());
  EXPECT_TRUE(start->untangle->success());
  EXPECT_EQ(slab.points, original.points) << "untangle_start changed its input";
  request.start = start;
  for (int repeat = 0; repeat < 2; ++repeat) {
    mesh::HexMesh reused = slab;
    const optimizers::OptimizeResult r = optimizers::optimize(reused, request);
    EXPECT_EQ(reused.points, direct.points);
    EXPECT_EQ(r.after.scaled_jacobian.min, d.after.scaled_jacobian.min);
    EXPECT_EQ(r.before.tangled, d.before.tangled);
    ASSERT_TRUE(r.boundary.has_value());
    EXPECT_EQ(r.boundary->deviation.max, d.boundary->deviation.max);
  }
  request.boundary = optimizers::BoundaryMode::kFixed;
  mesh::HexMesh other = slab;
  EXPECT_THROW(optimizers::optimize(other, request), InputError) << "a slide start with boundary fixed";
}

TEST(BoundarySlide, AQuadMeshHasNoSurfaceToSlideOn) {
  mesh::QuadMesh q = perturbed_rectangle(4, 0.2, 1);
  optimizers::OptimizeRequest request;
  request.boundary = optimizers::BoundaryMode::kSlide;
  try {
    optimizers::optimize(q, request);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quad mesh is a surface itself"), std::string::npos) << e.what();
  }
  EXPECT_THROW(optimizers::parse_boundary_mode("sideways"), InputError);
}

}  // namespace
}  // namespace hexshape::testing
