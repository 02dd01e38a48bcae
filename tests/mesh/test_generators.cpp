// Generators: structured box and rectangle geometry, and the seeded perturbation (deterministic,
// seed-dependent, never tangling, leaving boundary and fixed nodes exactly where they were).
#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "mesh/generators.hpp"
#include "mesh/topology.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

template <int K>
int tangled_cells(const mesh::CellMesh<K>& m) {
  int tangled = 0;
  for (int c = 0; c < m.num_cells(); ++c) tangled += mesh::cell_tangled(mesh::cell_points(m, c));
  return tangled;
}

bool same_points(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  return a.cols() == b.cols() && (a.array() == b.array()).all();
}

TEST(Generators, StructuredBoxGeometry) {
  const Eigen::Vector3d lo(-1, 2, 0.5), hi(3, 2.5, 4.5);
  const int nx = 4, ny = 2, nz = 5;
  const mesh::HexMesh m = mesh::structured_box(nx, ny, nz, lo, hi);
  ASSERT_EQ(m.num_points(), (nx + 1) * (ny + 1) * (nz + 1));
  ASSERT_EQ(m.num_cells(), nx * ny * nz);
  EXPECT_FALSE(m.has_fixed());
  const Eigen::Vector3d h((hi.x() - lo.x()) / nx, (hi.y() - lo.y()) / ny, (hi.z() - lo.z()) / nz);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const Eigen::Vector3d p = m.points.col(i + (nx + 1) * (j + (ny + 1) * k));
        EXPECT_NEAR(p.x(), lo.x() + i * h.x(), 1e-15 * 4);
        EXPECT_NEAR(p.y(), lo.y() + j * h.y(), 1e-15 * 4);
        EXPECT_NEAR(p.z(), lo.z() + k * h.z(), 1e-15 * 8);
      }
  // The extreme corners are exactly lo and hi.
  EXPECT_TRUE((m.points.col(0).array() == lo.array()).all());
  EXPECT_TRUE((m.points.col(m.num_points() - 1).array() == hi.array()).all());
  // Every corner determinant of a box cell is the product of the spacings.
  const double volume = h.prod();
  for (int c = 0; c < m.num_cells(); ++c)
    for (double det : mesh::hex_corner_determinants(mesh::cell_points(m, c))) EXPECT_NEAR(det, volume, 1e-12 * volume);
}

TEST(Generators, StructuredRectangleGeometry) {
  const int nx = 3, ny = 5;
  const mesh::QuadMesh m = mesh::structured_rectangle(nx, ny, Eigen::Vector2d(1, -2), Eigen::Vector2d(4, 3));
  ASSERT_EQ(m.num_points(), (nx + 1) * (ny + 1));
  ASSERT_EQ(m.num_cells(), nx * ny);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const Eigen::Vector3d p = m.points.col(i + (nx + 1) * j);
      EXPECT_NEAR(p.x(), 1.0 + i, 1e-15 * 4);
      EXPECT_NEAR(p.y(), -2.0 + j, 1e-15 * 4);
      EXPECT_EQ(p.z(), 0.0);
    }
  for (int c = 0; c < m.num_cells(); ++c)
    for (double det : mesh::quad_corner_determinants(mesh::cell_points(m, c))) EXPECT_NEAR(det, 1.0, 1e-13);
}

TEST(Generators, RejectBadParameters) {
  EXPECT_THROW(mesh::structured_box(0, 1, 1), InputError);
  EXPECT_THROW(mesh::structured_box(1, -3, 1), InputError);
  EXPECT_THROW(mesh::structured_box(1, 1, 1, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 1)), InputError);
  EXPECT_THROW(mesh::structured_box(2000, 2000, 2000), InputError);  // more nodes than an int holds
  EXPECT_THROW(mesh::structured_rectangle(1, 0), InputError);
  EXPECT_THROW(mesh::structured_rectangle(2, 2, Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 2)), InputError);
  mesh::HexMesh m = mesh::structured_box(2, 2, 2);
  mesh::PerturbOptions o;
  o.amplitude = -0.1;
  EXPECT_THROW(mesh::perturb_free_nodes(m, o), InputError);
  o.amplitude = std::nan("");
  EXPECT_THROW(mesh::perturb_free_nodes(m, o), InputError);
}

TEST(Generators, PerturbationIsDeterministicForASeed) {
  mesh::PerturbOptions o;
  o.seed = 1234;
  mesh::HexMesh a = mesh::structured_box(4, 3, 5), b = a, c = a;
  const mesh::PerturbReport ra = mesh::perturb_free_nodes(a, o);
  const mesh::PerturbReport rb = mesh::perturb_free_nodes(b, o);
  EXPECT_TRUE(same_points(a.points, b.points));
  EXPECT_EQ(ra.moved, rb.moved);
  EXPECT_EQ(ra.redraws, rb.redraws);
  EXPECT_GT(ra.moved, 0);
  o.seed = 1235;
  mesh::perturb_free_nodes(c, o);
  EXPECT_FALSE(same_points(a.points, c.points));

  mesh::QuadMesh qa = mesh::structured_rectangle(5, 4), qb = qa, qc = qa;
  o.seed = 99;
  mesh::perturb_free_nodes(qa, o);
  mesh::perturb_free_nodes(qb, o);
  EXPECT_TRUE(same_points(qa.points, qb.points));
  o.seed = 100;
  mesh::perturb_free_nodes(qc, o);
  EXPECT_FALSE(same_points(qa.points, qc.points));
}

// Over many seeds and amplitudes up to 0.5 no cell tangles; boundary and fixed nodes keep their
// exact coordinates, free nodes move, and quads stay in their plane.
template <int K>
void check_perturbations(const mesh::CellMesh<K>& original) {
  const mesh::Topology<K> topology = mesh::build_topology(original);
  const mesh::FreeNodes free = mesh::free_nodes(original, topology);
  for (double amplitude : {0.05, 0.2, 0.35, 0.5}) {
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
      SCOPED_TRACE(::testing::Message() << "amplitude " << amplitude << " seed " << seed);
      mesh::CellMesh<K> m = original;
      mesh::PerturbOptions o;
      o.amplitude = amplitude;
      o.seed = seed;
      const mesh::PerturbReport r = mesh::perturb_free_nodes(m, o);
      ASSERT_EQ(tangled_cells(m), 0);
      EXPECT_EQ(r.moved + r.left_alone, free.size());
      int moved = 0;
      for (int v = 0; v < m.num_points(); ++v) {
        const bool same = (m.points.col(v).array() == original.points.col(v).array()).all();
        if (free.index[v] < 0) {
          EXPECT_TRUE(same) << "fixed or boundary node " << v << " moved";
        } else {
          moved += !same;
        }
        if constexpr (K == 4) {
          EXPECT_EQ(m.points(2, v), original.points(2, v));
        }
      }
      EXPECT_EQ(moved, r.moved);
    }
  }
}

TEST(Generators, PerturbationNeverTanglesAndKeepsFixedNodes) {
  mesh::HexMesh hexes = mesh::structured_box(5, 4, 3, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, 1, 9));
  hexes.fixed.assign(hexes.num_points(), 0);
  for (int v = 0; v < hexes.num_points(); v += 7) hexes.fixed[v] = 1;
  check_perturbations(hexes);
  mesh::QuadMesh quads = mesh::structured_rectangle(7, 6, Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 3));
  quads.fixed.assign(quads.num_points(), 0);
  for (int v = 0; v < quads.num_points(); v += 5) quads.fixed[v] = 1;
  check_perturbations(quads);
}

TEST(Generators, ZeroAmplitudeMovesNothing) {
  mesh::HexMesh m = mesh::structured_box(3, 3, 3);
  const Eigen::Matrix3Xd before = m.points;
  mesh::PerturbOptions o;
  o.amplitude = 0.0;
  const mesh::PerturbReport r = mesh::perturb_free_nodes(m, o);
  EXPECT_TRUE(same_points(m.points, before));
  EXPECT_EQ(r.redraws, 0);
}

TEST(Generators, SplitMixUniformStaysInRange) {
  mesh::SplitMix64 a(7), b(7), c(8);
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const double u = a.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    EXPECT_EQ(u, b.uniform());
    sum += u;
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.02);
  EXPECT_NE(mesh::SplitMix64(7).next(), c.next());
}

}  // namespace
}  // namespace hexshape::testing
