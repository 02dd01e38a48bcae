#include "boundary/sliding_map.hpp"

#include "mesh/generators.hpp"
#include "mesh/topology.hpp"

#include <gtest/gtest.h>

#include <random>

namespace hexshape::boundary {
namespace {

std::vector<int> boundary_nodes(const mesh::HexMesh& m) {
  const auto topology = mesh::build_topology(m);
  std::vector<int> nodes;
  for (int v = 0; v < m.num_points(); ++v)
    if (topology.boundary_node[v]) nodes.push_back(v);
  return nodes;
}

TEST(SlidingMap, GivesTwoVariablesPerSurfaceNodeOnePerFeatureNodeNoneToCorners) {
  const mesh::HexMesh cube = mesh::structured_box(4, 4, 4);
  const SurfaceModel model(cube);
  const SlidingMap map(model, boundary_nodes(cube));
  EXPECT_EQ(map.num_variables(), 2 * 54 + 36);
  EXPECT_EQ(map.nodes().size(), 54u + 36u);
}

TEST(SlidingMap, EveryIterateStaysOnTheInputSurface) {
  const mesh::HexMesh cube = mesh::structured_box(4, 4, 4);
  const SurfaceModel model(cube);
  SlidingMap map(model, boundary_nodes(cube));
  Eigen::Matrix3Xd points = cube.points;
  map.rebase(points);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> offset(-0.4, 0.4);
  std::vector<double> u(map.num_variables());
  for (int round = 0; round < 5; ++round) {
    for (double& x : u) x = offset(rng);
    map.apply(u.data(), points);
    map.rebase(points);
    for (int v : map.nodes()) {
      const Eigen::Vector3d p = points.col(v);
      ASSERT_LT(model.distance_to_surface(p), 1e-14);
      ASSERT_LT((model.project(v, p) - p).norm(), 1e-14);  // still on its own patch or curve
    }
  }
}

TEST(SlidingMap, PullBackIsTheDerivativeAlongTheVariables) {
  // F(x) = sum over sliding nodes of |x - c|^2 with c off the surface; dF/dx = 2 (x - c).
  const mesh::HexMesh cube = mesh::structured_box(3, 3, 3);
  const SurfaceModel model(cube);
  SlidingMap map(model, boundary_nodes(cube));
  Eigen::Matrix3Xd points = cube.points;
  points.col(1) += Eigen::Vector3d(0.05, 0, 0);  // a bottom-edge node moved along its curve
  points.col(5) += Eigen::Vector3d(0.03, -0.02, 0);  // a bottom-face node moved in its plane
  map.rebase(points);
  const Eigen::Vector3d c(0.4, 0.3, 0.7);
  auto value = [&](const std::vector<double>& u) {
    Eigen::Matrix3Xd p = points;
    map.apply(u.data(), p);
    double f = 0;
    for (int v : map.nodes()) f += (p.col(v) - c).squaredNorm();
    return f;
  };
  Eigen::Matrix3Xd grad = Eigen::Matrix3Xd::Zero(3, points.cols());
  for (int v : map.nodes()) grad.col(v) = 2.0 * (points.col(v) - c);
  std::vector<double> g(map.num_variables());
  map.pull_back(grad, g.data());
  std::vector<double> u(map.num_variables(), 0.0);
  const double h = 1e-6;
  for (int i = 0; i < map.num_variables(); ++i) {
    u[i] = h;
    const double fp = value(u);
    u[i] = -h;
    const double fm = value(u);
    u[i] = 0;
    EXPECT_NEAR(g[i], (fp - fm) / (2 * h), 1e-7) << "variable " << i;
  }
}

}  // namespace
}  // namespace hexshape::boundary
