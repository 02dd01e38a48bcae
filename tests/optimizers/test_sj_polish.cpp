// The scaled-Jacobian polish (sj_polish.hpp): its corner gradients against central differences,
// and the stage's promise: min SJ never lower, worst kappa/3 never higher, nothing tangled, the
// boundary where it belongs, and a real rise of the min SJ on a distorted mesh.
#include "boundary/surface_deviation.hpp"
#include "boundary/surface_model.hpp"
#include "mesh/element_geometry.hpp"
#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"
#include "optimizers/sj_polish.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hexshape::testing {
namespace {

double corner_sj(const Eigen::Matrix<double, 3, 8>& x, int k) {
  Eigen::Matrix3d T;
  for (int j = 0; j < 3; ++j) T.col(j) = x.col(mesh::kHexCornerNeighbors[k][j]) - x.col(k);
  return T.determinant() / (T.col(0).norm() * T.col(1).norm() * T.col(2).norm());
}

double corner_kappa(const Eigen::Matrix<double, 3, 8>& x, int k) {
  Eigen::Matrix3d T;
  for (int j = 0; j < 3; ++j) T.col(j) = x.col(mesh::kHexCornerNeighbors[k][j]) - x.col(k);
  return T.norm() * T.inverse().norm() / 3.0;
}

// Moves the face nodes of a unit-box mesh within their faces by uniform offsets in [-a, a]
// (coordinates on the box's planes stay).
void distort_faces(mesh::HexMesh& m, double a, unsigned seed) {
  const boundary::SurfaceModel probe(m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-a, a);
  for (int v = 0; v < m.num_points(); ++v) {
    if (probe.kind(v) != boundary::NodeKind::kSurface) continue;
    for (int d = 0; d < 3; ++d)
      if (m.points(d, v) > 1e-12 && m.points(d, v) < 1 - 1e-12) m.points(d, v) += u(rng);
  }
}

TEST(SjPolish, CornerGradientsMatchCentralDifferences) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const mesh::HexMesh cube = mesh::structured_box(1, 1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::Matrix<double, 3, 8> x = mesh::cell_points(cube, 0);
    for (int k = 0; k < 8; ++k)
      for (int d = 0; d < 3; ++d) x(d, k) += u(rng);
    ASSERT_FALSE(mesh::cell_tangled(x));
    for (int k = 0; k < 8; ++k)
      for (int local = 0; local < 8; ++local) {
        const Eigen::Vector3d gs = optimizers::corner_sj_gradient(x, k, local);
        const Eigen::Vector3d gk = optimizers::corner_kappa_gradient(x, k, local);
        for (int d = 0; d < 3; ++d) {
          const double h = 1e-6;
          Eigen::Matrix<double, 3, 8> xp = x, xm = x;
          xp(d, local) += h;
          xm(d, local) -= h;
          EXPECT_NEAR(gs[d], (corner_sj(xp, k) - corner_sj(xm, k)) / (2 * h), 1e-7) << "SJ corner " << k << " node " << local;
          EXPECT_NEAR(gk[d], (corner_kappa(xp, k) - corner_kappa(xm, k)) / (2 * h), 1e-6 * std::max(1.0, std::abs(gk[d])))
              << "kappa corner " << k << " node " << local;
        }
      }
  }
}

void expect_polished(const mesh::HexMesh& input, const mesh::HexMesh& out, const optimizers::SjPolishReport& r) {
  const metrics::QualitySummary before = metrics::summarize(input), after = metrics::summarize(out);
  EXPECT_EQ(after.tangled, 0);
  EXPECT_GE(after.scaled_jacobian.min, before.scaled_jacobian.min);
  EXPECT_LE(after.condition.max, before.condition.max * (1 + 1e-12));
  EXPECT_NEAR(r.min_sj_after, after.scaled_jacobian.min, 1e-12);
  EXPECT_GT(r.moves, 0);
}

TEST(SjPolish, RaisesTheMinScaledJacobianWithTheBoundaryFixed) {
  const mesh::HexMesh input = perturbed_box(6, 0.35, 11);
  ASSERT_EQ(metrics::summarize(input).tangled, 0);
  mesh::HexMesh out = input;
  const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(out, {});
  expect_polished(input, out, r);
  EXPECT_GT(r.min_sj_after, r.min_sj_before + 0.05) << "the polish did not raise the min SJ";
  const mesh::HexTopology t = mesh::build_topology(input);
  for (int v = 0; v < input.num_points(); ++v) {
    if (t.boundary_node[v]) {
      EXPECT_EQ(out.points.col(v), input.points.col(v)) << "boundary node " << v << " moved";
    }
  }
}

// The nodes that hold the mesh's min SJ may let the kappa/3 around them rise up to the mesh's
// worst (trade_band); held to each node's own kappa (0) or trading everywhere (1), the polish
// keeps its promises all the same: min SJ no lower, worst kappa/3 no higher, nothing tangled.
// On screw2 (a polycube mesh, boundary fixed) the rule changes where the polish ends. That it
// pays after the shape stage (0.2716 held, 0.3376 traded) is checked end to end by
// Independent.real_polish.
TEST(SjPolish, NodesAtTheMinSjTradeKappaOnlyUpToTheMeshsWorst) {
  const mesh::HexMesh input = mesh::take_hex_mesh(mesh::read_mesh_file(shared_mesh("real/hexsmoothing_screw2_2699.mesh")));
  std::vector<mesh::HexMesh> out;
  for (const double band : {0.0, optimizers::SjPolishOptions{}.trade_band, 1.0}) {
    optimizers::SjPolishOptions o;
    o.trade_band = band;
    out.push_back(input);
    const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(out.back(), o);
    SCOPED_TRACE(band);
    expect_polished(input, out.back(), r);
    EXPECT_GT(r.min_sj_after, r.min_sj_before + 0.1);
  }
  EXPECT_FALSE(out[0].points == out[1].points) << "trade_band changed nothing";
  EXPECT_FALSE(out[1].points == out[2].points) << "trade_band changed nothing";
}

// The work is bounded in node visits (per sweep and in all), and a bounded polish is still one.
TEST(SjPolish, VisitsStayWithinTheirCaps) {
  const mesh::HexMesh input = perturbed_box(8, 0.35, 3);
  optimizers::SjPolishOptions o;
  o.max_visits_per_sweep = 30;
  o.max_visits = 100;
  mesh::HexMesh out = input;
  const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(out, o);
  expect_polished(input, out, r);
  EXPECT_LE(r.visits, 100);
  EXPECT_GE(r.sweeps, 4);  // 30 + 30 + 30 + 10
  mesh::HexMesh free_run = input;
  EXPECT_GT(optimizers::polish_scaled_jacobian(free_run, {}).visits, 100);
}

TEST(SjPolish, SlidingNodesStayOnTheirFacesAndCornersStay) {
  mesh::HexMesh input = perturbed_box(5, 0.3, 7);
  // Distort the boundary within its faces: a sliding boundary can undo it, a fixed one cannot.
  distort_faces(input, 0.06, 2);
  ASSERT_EQ(metrics::summarize(input).tangled, 0);
  auto surface = std::make_shared<const boundary::SurfaceModel>(input);
  mesh::HexMesh fixed = input, slid = input;
  const optimizers::SjPolishReport rf = optimizers::polish_scaled_jacobian(fixed, {});
  optimizers::SjPolishOptions o;
  o.surface = surface;
  const optimizers::SjPolishReport rs = optimizers::polish_scaled_jacobian(slid, o);
  expect_polished(input, slid, rs);
  EXPECT_GT(rs.min_sj_after, rf.min_sj_after) << "sliding did not help";
  for (int v = 0; v < input.num_points(); ++v) {
    switch (surface->kind(v)) {
      case boundary::NodeKind::kCorner: EXPECT_EQ(slid.points.col(v), input.points.col(v)); break;
      case boundary::NodeKind::kSurface:
      case boundary::NodeKind::kFeature:
        EXPECT_LT((surface->project(v, slid.points.col(v)) - slid.points.col(v)).norm(), 1e-12) << "node " << v;
        break;
      default: break;
    }
  }
}

// Off the surface (off_surface) a node goes no farther than the tolerance; pulled back
// (max_displacement) it ends nearer its anchor; neither lowers the min SJ or raises the worst
// kappa/3.
TEST(SjPolish, LiftedNodesStayWithinTheToleranceAndPulledNodesComeBack) {
  const mesh::HexMesh undistorted = perturbed_box(5, 0.3, 7);
  mesh::HexMesh input = undistorted;
  distort_faces(input, 0.08, 3);
  ASSERT_EQ(metrics::summarize(input).tangled, 0);
  auto surface = std::make_shared<const boundary::SurfaceModel>(input);
  optimizers::SjPolishOptions o;
  o.surface = surface;
  o.off_surface = 0.01;
  o.anchor = &undistorted.points;
  o.max_displacement = 0.005;
  mesh::HexMesh out = input;
  const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(out, o);
  expect_polished(input, out, r);
  EXPECT_GT(r.pulled, 0) << "no node was pulled back";
  const double radius = o.max_displacement * surface->diagonal();
  int nearer = 0;
  for (int v = 0; v < input.num_points(); ++v) {
    const boundary::NodeKind k = surface->kind(v);
    if (k == boundary::NodeKind::kCorner) {
      // A corner moves only off the surface, within the tolerance (or pulled back nearer).
      const double moved = (out.points.col(v) - input.points.col(v)).norm();
      if (moved > 0.0) EXPECT_LE(surface->distance_to_surface(out.points.col(v)), o.off_surface * surface->diagonal() + 1e-12) << "corner " << v;
      continue;
    }
    if (k != boundary::NodeKind::kSurface && k != boundary::NodeKind::kFeature) continue;
    const double off = (surface->project(v, out.points.col(v)) - out.points.col(v)).norm();
    const double to_anchor = (out.points.col(v) - undistorted.points.col(v)).norm();
    const double was = (input.points.col(v) - undistorted.points.col(v)).norm();
    // A pulled node may be off the surface by up to its pull; a lifted one by the tolerance.
    if (off > o.off_surface * surface->diagonal() + 1e-12) {
      EXPECT_LE(to_anchor, was) << "node " << v;
    }
    nearer += to_anchor < was - 1e-12 && was > radius;
  }
  EXPECT_GT(nearer, 0);
}

// The unit box (3^3 hexes) with its corner node 0 moved to (0.2, 0, 0), along the edge y = z = 0:
// at a feature angle of 10 degrees it and its neighbours 4 and 16 are corners (pinned), and node 1
// slides along a straight curve, so the three edge directions at node 0 and its corner SJ (0.73,
// the mesh's lowest) cannot change while the corners stay. With off_surface the corner node may
// move in space, within the tolerance of the surface, and the min SJ rises; without, it stays.
TEST(SjPolish, ACornerWhoseEdgesAreFeaturesLeavesItsPlaceOnlyWithinTheTolerance) {
  mesh::HexMesh input = mesh::structured_box(3, 3, 3);
  input.points.col(0) << 0.2, 0.0, 0.0;
  auto surface = std::make_shared<const boundary::SurfaceModel>(input, boundary::SurfaceModelOptions{.feature_angle = 10.0});
  for (int corner : {0, 4, 16}) ASSERT_EQ(surface->kind(corner), boundary::NodeKind::kCorner) << corner;
  ASSERT_EQ(surface->kind(1), boundary::NodeKind::kFeature);
  optimizers::SjPolishOptions o;
  o.surface = surface;
  mesh::HexMesh pinned = input;
  const optimizers::SjPolishReport rp = optimizers::polish_scaled_jacobian(pinned, o);
  o.off_surface = 0.02;
  mesh::HexMesh lifted = input;
  const optimizers::SjPolishReport rl = optimizers::polish_scaled_jacobian(lifted, o);
  expect_polished(input, lifted, rl);
  EXPECT_GT(rl.min_sj_after, rp.min_sj_after + 1e-3) << "the corners did not move";
  int moved = 0;
  for (int v = 0; v < input.num_points(); ++v) {
    if (surface->kind(v) != boundary::NodeKind::kCorner) continue;
    EXPECT_EQ(pinned.points.col(v), input.points.col(v)) << "corner " << v << " moved with off_surface 0";
    if (lifted.points.col(v) == input.points.col(v)) continue;
    ++moved;
    EXPECT_LE(surface->distance_to_surface(lifted.points.col(v)), o.off_surface * surface->diagonal() + 1e-12) << "corner " << v;
  }
  EXPECT_GT(moved, 0);
}


// A box whose top face bulges (z scaled by 1 + b sin(pi x) sin(pi y)): a curved patch, on which
// sliding and lifted nodes move the boundary's quads across the input's surface, so the input's
// nodes (backward) can end farther from the result's boundary than any result node is from the
// input's surface (forward).
mesh::HexMesh bulged_box(int n, double perturb, double distort, double bulge, unsigned seed) {
  mesh::HexMesh m = perturbed_box(n, perturb, seed);
  distort_faces(m, distort, seed + 1);
  for (int v = 0; v < m.num_points(); ++v) {
    const double x = m.points(0, v), y = m.points(1, v);
    m.points(2, v) *= 1.0 + bulge * std::sin(M_PI * x) * std::sin(M_PI * y);
  }
  return m;
}

// Without a bound the polish's lifted and sliding nodes take the two-sided distance past a cap;
// with max_deviation it stays within it, both ways (surface_deviation's figures, the measure the
// bound is written in), the polish's promises hold, and the thread count changes nothing.
TEST(SjPolish, TheTwoSidedSurfaceDistanceStaysWithinTheBound) {
  const mesh::HexMesh input = bulged_box(5, 0.25, 0.06, 0.25, 7);
  ASSERT_EQ(metrics::summarize(input).tangled, 0);
  auto surface = std::make_shared<const boundary::SurfaceModel>(input);
  optimizers::SjPolishOptions o;
  o.surface = surface;
  o.off_surface = 0.01;
  o.max_visits = 3000;
  o.anchor = &input.points;
  mesh::HexMesh free = input;
  const optimizers::SjPolishReport rf = optimizers::polish_scaled_jacobian(free, o);
  expect_polished(input, free, rf);
  const boundary::SurfaceDeviation unbounded = boundary::surface_deviation(input, free);
  // Measured: forward 0.0101 (the lifted nodes' tolerance), backward 0.0217. A cap between the
  // two binds through the backward direction, which a bound on each node's own distance misses.
  const double cap = 0.012;
  ASSERT_GT(unbounded.max_backward, 1.5 * cap) << "the unbounded polish stays within the cap: the case tests nothing";
  ASSERT_LT(unbounded.max_forward, cap);
  o.max_deviation = cap;
  o.threads = 2;
  mesh::HexMesh bounded = input;
  const optimizers::SjPolishReport rb = optimizers::polish_scaled_jacobian(bounded, o);
  expect_polished(input, bounded, rb);
  const boundary::SurfaceDeviation within = boundary::surface_deviation(input, bounded);
  EXPECT_LE(within.max_backward, cap * (1 + 1e-12));
  EXPECT_LE(within.max_forward, cap * (1 + 1e-12));
  EXPECT_GT(rb.deviation_refusals, 0);
  o.threads = 1;
  mesh::HexMesh again = input;
  optimizers::polish_scaled_jacobian(again, o);
  EXPECT_EQ(again.points, bounded.points) << "1 thread against 2";
}

// Where the start is already farther than the cap (a shape stage's result, here boundary nodes
// lifted off the input's bulge), no point of it goes farther than it was: the two-sided distance
// does not grow, and each node's own distance stays within the cap or where it was.
TEST(SjPolish, AStartFartherThanTheBoundGetsNoFarther) {
  const mesh::HexMesh input = bulged_box(5, 0.25, 0.06, 0.25, 7);
  auto surface = std::make_shared<const boundary::SurfaceModel>(input);
  mesh::HexMesh start = input;
  for (int v = 0; v < start.num_points(); ++v)
    if (surface->kind(v) == boundary::NodeKind::kSurface && start.points(2, v) > 1.0 && (v % 3) == 0) start.points(2, v) += 0.02;
  ASSERT_EQ(metrics::summarize(start).tangled, 0);
  const boundary::SurfaceDeviation before = boundary::surface_deviation(input, start);
  ASSERT_GT(before.max, 0.005);
  optimizers::SjPolishOptions o;
  o.surface = surface;
  o.off_surface = 0.03;
  o.max_visits = 3000;
  o.anchor = &input.points;
  o.max_deviation = 0.002;
  mesh::HexMesh out = start;
  const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(out, o);
  expect_polished(start, out, r);
  const boundary::SurfaceDeviation after = boundary::surface_deviation(input, out);
  EXPECT_LE(after.max, before.max * (1 + 1e-12));
  const double cap = o.max_deviation * surface->diagonal();
  for (int v = 0; v < input.num_points(); ++v)
    EXPECT_LE(after.node_distance[v], std::max(cap, before.node_distance[v]) * (1 + 1e-12)) << "node " << v;
}

// A visit that moved nothing is not made again while nothing around it moved: the same mesh and
// the same report as making every visit, bit for bit, with fewer visits made.
TEST(SjPolish, AFailedVisitIsNotMadeAgainUntilACellAroundItChanges) {
  for (const mesh::HexMesh& input : {perturbed_box(6, 0.35, 11),
                                     mesh::take_hex_mesh(mesh::read_mesh_file(shared_mesh("mesquite/1000hex-block-internal-bias.vtk")))}) {
    optimizers::SjPolishOptions every;
    every.remember_failed_visits = false;
    mesh::HexMesh remembered = input, made = input;
    const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(remembered, {});
    const optimizers::SjPolishReport all = optimizers::polish_scaled_jacobian(made, every);
    expect_polished(input, remembered, r);
    EXPECT_TRUE(remembered.points == made.points) << "remembering failed visits changed the result";
    EXPECT_EQ(r.moves, all.moves);
    EXPECT_EQ(r.visits, all.visits);
    EXPECT_EQ(r.sweeps, all.sweeps);
    EXPECT_EQ(r.min_sj_after, all.min_sj_after);
    EXPECT_EQ(r.worst_condition_after, all.worst_condition_after);
    EXPECT_GT(r.skipped, 0) << "no visit was remembered";
    EXPECT_EQ(all.skipped, 0);
  }
}

// No SJ exceeds 1: a mesh whose min SJ is within the tolerance of it is left as it is, no sweep made.
TEST(SjPolish, AnIdealMeshIsLeftAsItIs) {
  const mesh::HexMesh input = mesh::structured_box(4, 4, 4);
  mesh::HexMesh out = input;
  const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(out, {});
  EXPECT_EQ(r.sweeps, 0);
  EXPECT_EQ(r.visits, 0);
  EXPECT_TRUE(out.points == input.points);
  EXPECT_EQ(r.min_sj_after, r.min_sj_before);
}

}  // namespace
}  // namespace hexshape::testing
