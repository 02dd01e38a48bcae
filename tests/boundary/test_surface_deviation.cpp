#include "boundary/surface_deviation.hpp"

#include "boundary/surface_model.hpp"
#include "mesh/topology.hpp"

#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

namespace hexshape::boundary {
namespace {

TEST(SurfaceDeviation, IsZeroForTheSameMeshAndExactForAScaledCube) {
  const mesh::HexMesh cube = mesh::structured_box(3, 3, 3);
  const SurfaceDeviation same = surface_deviation(cube, cube);
  EXPECT_EQ(same.max, 0.0);
  EXPECT_EQ(same.mean, 0.0);

  // Scaled by 1.1 about the centre: the larger cube's corners are 0.05 sqrt(3) from the unit
  // cube, its face nodes 0.05; every unit-cube node is 0.05 from the larger cube's faces.
  mesh::HexMesh big = cube;
  big.points = ((cube.points.colwise() - Eigen::Vector3d::Constant(0.5)) * 1.1).colwise() + Eigen::Vector3d::Constant(0.5);
  const SurfaceDeviation d = surface_deviation(cube, big);
  const double diagonal = std::sqrt(3.0);
  EXPECT_NEAR(d.diagonal, diagonal, 1e-15);
  EXPECT_NEAR(d.max_forward, 0.05 * std::sqrt(3.0) / diagonal, 1e-12);
  EXPECT_NEAR(d.max_backward, 0.05 / diagonal, 1e-12);
  EXPECT_NEAR(d.max, d.max_forward, 0.0);
  EXPECT_NEAR(d.node_distance[0], 0.05 * std::sqrt(3.0), 1e-12);  // a corner
  EXPECT_EQ(d.node_distance[1 + 4 * (1 + 4 * 1)], 0.0);            // an interior node
  // Mean: forward 24 face nodes at 0.05, 24 edge nodes at 0.05 sqrt 2, 8 corners at 0.05 sqrt 3;
  // backward all 56 boundary nodes at 0.05.
  const double mean = (24 * 0.05 + 24 * 0.05 * std::sqrt(2.0) + 8 * 0.05 * std::sqrt(3.0) + 56 * 0.05) / 112.0;
  EXPECT_NEAR(d.mean, mean / diagonal, 1e-12);
}

// The shared README's figures for the published Livesu et al. results against their inputs were
// measured by an independent implementation; ours must match them at the printed precision.
TEST(SurfaceDeviation, MatchesThePublishedOutputsDeviationInTheSharedReadme) {
  std::ifstream in(testing::shared_mesh("real/README.md"));
  ASSERT_TRUE(in) << "missing " << testing::shared_mesh("real/README.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string flat = std::regex_replace(text.str(), std::regex("\\s+"), " ");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(flat, m,
                                std::regex("Hausdorff distance between input and output boundary is ([0-9.]+)% of the "
                                           "diagonal on dragon and ([0-9.]+)% on armadillo \\(mean ([0-9.]+)% and ([0-9.]+)%\\)")))
      << "the README's deviation sentence changed";
  const struct {
    const char* name;
    double hausdorff, mean;
  } cases[] = {{"dragon", std::stod(m[1]), std::stod(m[3])}, {"armadillo", std::stod(m[2]), std::stod(m[4])}};
  for (const auto& c : cases) {
    const std::string base = std::string("real/livesu2015_") + c.name;
    const mesh::HexMesh input = mesh::take_hex_mesh(mesh::read_mesh_file(testing::shared_mesh(base + "_in.mesh")));
    const mesh::HexMesh output = mesh::take_hex_mesh(mesh::read_mesh_file(testing::shared_mesh(base + "_out.mesh")));
    const SurfaceDeviation d = surface_deviation(input, output);
    EXPECT_NEAR(100.0 * d.max, c.hausdorff, 0.05) << c.name;
    EXPECT_NEAR(100.0 * d.mean, c.mean, 0.005) << c.name;
  }
}


// The pieces a bound on the deviation is built from give its figures to the bit: each node's
// forward distance is SurfaceModel::distance_to_quads and the distance to its nearest quad
// (nearest_quads, quad_distance); the backward maximum is the largest of the input nodes'.
TEST(SurfaceDeviation, ItsPiecesGiveItsFiguresToTheBit) {
  const mesh::HexMesh reference = mesh::structured_box(4, 3, 3);
  mesh::HexMesh other = reference;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int v = 0; v < other.num_points(); ++v)
    for (int d = 0; d < 3; ++d) other.points(d, v) += u(rng);
  const SurfaceDeviation s = surface_deviation(reference, other);
  const SurfaceModel model(reference);
  const mesh::HexTopology topology = mesh::build_topology(reference);
  const auto& quads = topology.boundary_faces;
  std::vector<int> nodes;
  for (int v = 0; v < reference.num_points(); ++v)
    if (topology.boundary_node[v]) nodes.push_back(v);
  Eigen::Matrix3Xd at(3, nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) at.col(i) = other.points.col(nodes[i]);
  const std::vector<int> near = nearest_quads(reference.points, quads, at, 2);
  const auto distance = [&](const Eigen::Vector3d& p, const Eigen::Matrix3Xd& points, const std::array<int, 4>& q) {
    return quad_distance(p, points.col(q[0]), points.col(q[1]), points.col(q[2]), points.col(q[3]));
  };
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    EXPECT_EQ(model.distance_to_quads(at.col(i)), s.node_distance[nodes[i]]) << "node " << nodes[i];
    EXPECT_EQ(distance(at.col(i), reference.points, quads[near[i]]), s.node_distance[nodes[i]]) << "node " << nodes[i];
    // The hint (any quad) changes where the search starts, not the distance found.
    const std::vector<int> hints(nodes.size(), static_cast<int>(i % quads.size()));
    EXPECT_EQ(distance(at.col(i), reference.points, quads[nearest_quads(reference.points, quads, at, 1, &hints)[i]]),
              s.node_distance[nodes[i]]);
  }
  Eigen::Matrix3Xd input(3, nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) input.col(i) = reference.points.col(nodes[i]);
  const std::vector<int> back = nearest_quads(other.points, quads, input, 2);
  double worst = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) worst = std::max(worst, distance(input.col(i), other.points, quads[back[i]]));
  EXPECT_EQ(worst / s.diagonal, s.max_backward);
}

}  // namespace
}  // namespace hexshape::boundary
