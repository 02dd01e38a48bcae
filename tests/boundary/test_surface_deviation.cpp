#include "boundary/surface_deviation.hpp"

#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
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

}  // namespace
}  // namespace hexshape::boundary
