#include "boundary/surface_model.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/topology.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hexshape::boundary {
namespace {

int node_id(int i, int j, int k, int n) { return i + (n + 1) * (j + (n + 1) * k); }

TEST(SurfaceModel, ClassifiesTheCubeIntoSixPatchesTwelveCurvesAndEightCorners) {
  const mesh::HexMesh cube = mesh::structured_box(4, 4, 4);
  const SurfaceModel model(cube);
  EXPECT_EQ(model.num_patches(), 6);
  EXPECT_EQ(model.num_curves(), 12);
  EXPECT_EQ(model.num_feature_edges(), 12 * 4);
  EXPECT_EQ(model.count(NodeKind::kCorner), 8);
  EXPECT_EQ(model.count(NodeKind::kFeature), 12 * 3);
  EXPECT_EQ(model.count(NodeKind::kSurface), 6 * 9);
  EXPECT_EQ(model.count(NodeKind::kInterior), 27);
  EXPECT_EQ(model.kind(node_id(2, 2, 2, 4)), NodeKind::kInterior);
  EXPECT_EQ(model.kind(node_id(0, 0, 0, 4)), NodeKind::kCorner);
  EXPECT_EQ(model.kind(node_id(0, 0, 2, 4)), NodeKind::kFeature);
  EXPECT_EQ(model.kind(node_id(2, 2, 0, 4)), NodeKind::kSurface);
  EXPECT_NEAR(model.diagonal(), std::sqrt(3.0), 1e-15);
}

TEST(SurfaceModel, ProjectsOntoTheNodesOwnPatchOrCurveNeverAcrossAFeature) {
  const mesh::HexMesh cube = mesh::structured_box(4, 4, 4);
  const SurfaceModel model(cube);
  const int bottom = node_id(2, 2, 0, 4);  // on z = 0
  EXPECT_TRUE(model.project(bottom, {0.3, 0.4, 0.2}).isApprox(Eigen::Vector3d(0.3, 0.4, 0.0), 1e-14));
  // Closer to the face x = 1, but a bottom node stays on the bottom (clamped to its rim).
  EXPECT_TRUE(model.project(bottom, {1.05, 0.5, 0.3}).isApprox(Eigen::Vector3d(1.0, 0.5, 0.0), 1e-14));
  const int edge = node_id(0, 0, 2, 4);  // on the curve x = y = 0
  EXPECT_TRUE(model.project(edge, {0.1, 0.2, 0.55}).isApprox(Eigen::Vector3d(0.0, 0.0, 0.55), 1e-14));
  EXPECT_TRUE(model.project(edge, {0.0, 0.0, 1.7}).isApprox(Eigen::Vector3d(0.0, 0.0, 1.0), 1e-14));
  const int corner = node_id(4, 0, 0, 4);
  EXPECT_TRUE(model.project(corner, {0.5, 0.5, 0.5}).isApprox(Eigen::Vector3d(1.0, 0.0, 0.0), 1e-14));
  const int inside = node_id(1, 2, 3, 4);
  EXPECT_TRUE(model.project(inside, {0.3, 0.3, 0.3}).isApprox(Eigen::Vector3d(0.3, 0.3, 0.3)));
  EXPECT_NEAR(model.distance_to_surface({0.5, 0.5, 0.2}), 0.2, 1e-14);
  EXPECT_NEAR(model.distance_to_surface({1.3, 0.5, 0.5}), 0.3, 1e-14);
}

TEST(SurfaceModel, TangentsSpanThePatchPlaneOrFollowTheCurve) {
  const mesh::HexMesh cube = mesh::structured_box(3, 3, 3);
  const SurfaceModel model(cube);
  const auto t = model.tangents(node_id(1, 1, 3, 3), {0.4, 0.4, 1.0});  // top face
  ASSERT_EQ(t.cols(), 2);
  EXPECT_NEAR(t.col(0).dot(t.col(1)), 0.0, 1e-14);
  EXPECT_NEAR(t.col(0).norm(), 1.0, 1e-14);
  EXPECT_NEAR(t.col(1).norm(), 1.0, 1e-14);
  EXPECT_NEAR(t(2, 0), 0.0, 1e-14);
  EXPECT_NEAR(t(2, 1), 0.0, 1e-14);
  const auto c = model.tangents(node_id(1, 0, 0, 3), {0.3, 0.0, 0.0});  // the curve y = z = 0
  ASSERT_EQ(c.cols(), 1);
  EXPECT_NEAR(std::abs(c(0, 0)), 1.0, 1e-14);
  EXPECT_EQ(model.tangents(node_id(0, 0, 0, 3), {0, 0, 0}).cols(), 0);
}

TEST(SurfaceModel, TheFeatureAngleDecidesWhatIsSharp) {
  // A box whose top is bent by 20 degrees along x = 0.5: a feature at 15, none at 30.
  mesh::HexMesh box = mesh::structured_box(4, 2, 2);
  const double slope = std::tan(20.0 * M_PI / 180.0);
  for (int v = 0; v < box.num_points(); ++v) {
    const double x = box.points(0, v);
    if (x > 0.5) box.points(2, v) += box.points(2, v) * slope * (x - 0.5);
  }
  const SurfaceModel sharp(box, {.feature_angle = 15.0});
  const SurfaceModel smooth(box, {.feature_angle = 30.0});
  EXPECT_EQ(sharp.num_patches(), 7);
  EXPECT_EQ(smooth.num_patches(), 6);
}

// A 4^3 box whose top-face node (2, 2, 4) is pushed 1.5 cells down: the four hexes around it are
// tangled and the faces around it tilt by 56 degrees, sharper than the feature angle. Those
// creases are the fold's, not the shape's: no edge of a tangled hex is a feature, so the node is
// a surface node that may slide (it was a corner, pinned, with four feature edges meeting).
TEST(SurfaceModel, TheEdgesOfATangledHexAreNoFeatures) {
  mesh::HexMesh box = mesh::structured_box(4, 4, 4);
  const int pushed = node_id(2, 2, 4, 4);
  box.points(2, pushed) -= 1.5 * 0.25;
  int tangled = 0;
  for (int c = 0; c < box.num_cells(); ++c) tangled += mesh::cell_tangled(mesh::cell_points(box, c));
  ASSERT_EQ(tangled, 4);
  const SurfaceModel model(box);
  EXPECT_EQ(model.kind(pushed), NodeKind::kSurface);
  EXPECT_EQ(model.kind(node_id(1, 2, 4, 4)), NodeKind::kSurface);
  EXPECT_EQ(model.count(NodeKind::kCorner), 8);
  EXPECT_EQ(model.num_curves(), 12);
  EXPECT_EQ(model.num_patches(), 6);
  // The same dent under untangled hexes (the node pushed half a cell) is below the feature
  // angle at 35 degrees and a crease at 20: the rule is about tangled hexes, not dents.
  box.points(2, pushed) += 1.0 * 0.25;
  const SurfaceModel dent(box, {.feature_angle = 20.0});
  EXPECT_EQ(dent.kind(pushed), NodeKind::kCorner);
}

TEST(SurfaceModel, RefusesAnOutOfRangeFeatureAngleAndANonManifoldBoundary) {
  const mesh::HexMesh cube = mesh::structured_box(2, 2, 2);
  EXPECT_THROW(SurfaceModel(cube, {.feature_angle = 0.0}), InputError);
  EXPECT_THROW(SurfaceModel(cube, {.feature_angle = 180.0}), InputError);
  EXPECT_THROW(SurfaceModel(cube, {.feature_angle = std::nan("")}), InputError);
  // Two hexes that share one edge only: the boundary is not manifold along it.
  mesh::HexMesh pair = mesh::structured_box(2, 2, 1);
  pair.cells = {pair.cells[0], pair.cells[3]};
  try {
    SurfaceModel model(pair);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifold"), std::string::npos) << e.what();
  }
}

TEST(SurfaceModel, BuildsOnEveryRealPolycubeMesh) {
  for (const char* name : {"real/livesu2015_dragon_in.mesh", "real/livesu2015_armadillo_in.mesh",
                           "real/hexsmoothing_screw2_2699.mesh", "real/hexsmoothing_swivel2_7494.mesh"}) {
    const mesh::HexMesh m = mesh::take_hex_mesh(mesh::read_mesh_file(testing::shared_mesh(name)));
    const SurfaceModel model(m);
    const int boundary = m.num_points() - model.count(NodeKind::kInterior);
    EXPECT_GT(model.count(NodeKind::kSurface), boundary / 2) << name;
    EXPECT_GT(model.num_curves(), 0) << name;
    for (int v = 0; v < m.num_points(); ++v) {
      if (model.kind(v) == NodeKind::kInterior) continue;
      // Every boundary node lies on its own patch or curve: projecting it does not move it.
      ASSERT_LT((model.project(v, m.points.col(v)) - m.points.col(v)).norm(), 1e-12 * model.diagonal()) << name << " node " << v;
    }
  }
}

// A distributed run builds the model from the gathered boundary in a numbering of its own and
// views it from each piece (cli/distributed_surface.cpp): that must be the model of the mesh.
TEST(SurfaceModel, FromTheBoundaryAloneInAnotherNumberingItIsTheMeshsModel) {
  mesh::HexMesh m = mesh::structured_box(4, 3, 5);
  for (int v = 0; v < m.num_points(); ++v) {  // curved patches: tangent planes differ per triangle
    const Eigen::Vector3d p = m.points.col(v);
    m.points.col(v) += Eigen::Vector3d(0.1 * std::sin(3 * p.y()), 0.08 * p.x() * p.z(), 0.05 * std::cos(2 * p.x()));
  }
  const SurfaceModel model(m, {35.0, {}});
  // The boundary nodes numbered from the last to the first, the quads in the topology's order.
  const mesh::HexTopology topology = mesh::build_topology(m);
  std::vector<int> compact(m.num_points(), -1), boundary_nodes;
  for (int v = m.num_points() - 1; v >= 0; --v)
    if (topology.boundary_node[v]) {
      compact[v] = static_cast<int>(boundary_nodes.size());
      boundary_nodes.push_back(v);
    }
  BoundaryQuads b;
  for (auto q : topology.boundary_faces) {
    for (int& v : q) v = compact[v];
    b.quads.push_back(q);
  }
  b.points.resize(3, static_cast<Eigen::Index>(boundary_nodes.size()));
  for (std::size_t i = 0; i < boundary_nodes.size(); ++i) b.points.col(static_cast<Eigen::Index>(i)) = m.points.col(boundary_nodes[i]);
  b.diagonal = model.diagonal();
  const SurfaceModel whole(b, {35.0, {}});
  const SurfaceModel view = whole.renumbered(compact);
  ASSERT_EQ(view.kinds().size(), model.kinds().size());
  EXPECT_EQ(view.num_patches(), model.num_patches());
  EXPECT_EQ(view.num_curves(), model.num_curves());
  EXPECT_EQ(view.num_feature_edges(), model.num_feature_edges());
  EXPECT_GT(model.count(NodeKind::kFeature), 0);
  for (int v = 0; v < m.num_points(); ++v) {
    ASSERT_EQ(view.kind(v), model.kind(v)) << "node " << v;
    ASSERT_EQ(view.patch_of(v), model.patch_of(v)) << "node " << v;
    const Eigen::Vector3d p = m.points.col(v) + Eigen::Vector3d(0.013, -0.021, 0.017);
    Eigen::Vector3d du, dv;
    EXPECT_EQ(view.project_with_direction(v, p, dv), model.project_with_direction(v, p, du)) << "node " << v;
    EXPECT_EQ(dv, du) << "node " << v;
    EXPECT_EQ(view.distance_to_surface(p), model.distance_to_surface(p));
  }
  // Releasing nodes on the view is releasing them when the model is made.
  const std::vector<int> released = {0, 7, 19};
  const SurfaceModel rebuilt(m, {35.0, released});
  const SurfaceModel marked = model.with_released(released);
  EXPECT_EQ(marked.kinds(), rebuilt.kinds());
  EXPECT_EQ(marked.count(NodeKind::kReleased), rebuilt.count(NodeKind::kReleased));
  EXPECT_GT(marked.count(NodeKind::kReleased), 0);
}

}  // namespace
}  // namespace hexshape::boundary
