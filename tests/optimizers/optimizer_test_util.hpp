#pragma once
// Meshes and checks shared by the optimizer tests: seeded perturbed boxes, the bent L-shaped
// channel on which Laplacian smoothing tangles, a run helper, and a tangle check that also
// catches planar quads flipped as a whole (which the per-quad own-normal test cannot see).
#include "mesh/element_geometry.hpp"
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/topology.hpp"
#include "metrics/quality.hpp"
#include "optimizers/optimizer.hpp"
#include "optimizers/problem.hpp"
#include "optimizers/registry.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hexshape::testing {

inline mesh::HexMesh perturbed_box(int n, double amplitude, std::uint64_t seed) {
  mesh::HexMesh m = mesh::structured_box(n, n, n);
  mesh::PerturbOptions p;
  p.amplitude = amplitude;
  p.seed = seed;
  if (amplitude > 0) mesh::perturb_free_nodes(m, p);
  return m;
}

inline mesh::QuadMesh perturbed_rectangle(int n, double amplitude, std::uint64_t seed) {
  mesh::QuadMesh m = mesh::structured_rectangle(n, n);
  mesh::PerturbOptions p;
  p.amplitude = amplitude;
  p.seed = seed;
  if (amplitude > 0) mesh::perturb_free_nodes(m, p);
  return m;
}

// An L-shaped channel of unit width bent around the re-entrant corner (1, 1) of the domain
// [0,2]^2 minus (1,2]^2: `rows` + 1 L-shaped grid lines from the outer wall (through (0, 0)) to
// the inner wall (through (1, 1)), each cut into 2 `legs` cells, half on the vertical leg and
// half on the horizontal one. The re-entrant corner is then a boundary node in the middle of a
// grid line, shared by two quads with 135 degree corners: converged Laplacian smoothing (the
// discrete harmonic map of this connectivity) pulls the grid lines across the corner into the
// notch and folds the quads there when rows > legs (the reason Winslow smoothing exists).
inline mesh::QuadMesh bent_channel(int legs, int rows) {
  mesh::QuadMesh m;
  m.points.resize(3, (2 * legs + 1) * (rows + 1));
  auto id = [&](int i, int j) { return i + (2 * legs + 1) * j; };
  for (int j = 0; j <= rows; ++j) {
    const double s = static_cast<double>(j) / rows;  // row j is the L through (s, s)
    for (int i = 0; i <= 2 * legs; ++i) {
      Eigen::Vector3d p;
      if (i <= legs) p << s, 2.0 - (2.0 - s) * i / legs, 0.0;
      else p << s + (2.0 - s) * (i - legs) / legs, s, 0.0;
      m.points.col(id(i, j)) = p;
    }
  }
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < 2 * legs; ++i) m.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

// A unit normal shared by every cell of a planar quad mesh (their own normals agree), or zero.
inline Eigen::Vector3d plane_normal(const mesh::QuadMesh& m) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int c = 0; c < m.num_cells(); ++c) sum += mesh::quad_normal(mesh::cell_points(m, c));
  if (sum.norm() == 0) return sum;
  const Eigen::Vector3d n = sum.normalized();
  for (int c = 0; c < m.num_cells(); ++c)
    if (mesh::quad_normal(mesh::cell_points(m, c)).dot(n) < 1.0 - 1e-9) return Eigen::Vector3d::Zero();
  return n;
}

// Corners whose area is <= 0 measured along the fixed normal n of a planar mesh.
inline int flipped_corners(const Eigen::Matrix3Xd& points, const mesh::QuadMesh& m, const Eigen::Vector3d& n) {
  int count = 0;
  for (const auto& cell : m.cells)
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d x = points.col(cell[k]);
      const Eigen::Vector3d e1 = points.col(cell[mesh::kQuadCornerNeighbors[k][0]]) - x;
      const Eigen::Vector3d e2 = points.col(cell[mesh::kQuadCornerNeighbors[k][1]]) - x;
      count += !(e1.cross(e2).dot(n) > 0.0);
    }
  return count;
}

struct OptimizerRun {
  std::unique_ptr<optimizers::Problem> problem;
  Eigen::VectorXd x;
  optimizers::Summary summary;
};

template <int K>
OptimizerRun run_optimizer(const mesh::CellMesh<K>& m, const std::string& optimizer, const std::string& metric,
                  const optimizers::ProblemOptions& problem_options,
                  const optimizers::OptimizerOptions& options = {}) {
  OptimizerRun r;
  r.problem = optimizers::make_problem(m, metric, problem_options);
  r.x = r.problem->initial_point();
  r.summary = optimizers::make_optimizer(optimizer)->minimize(*r.problem, r.x, options);
  return r;
}

// The registered shape optimizers (every registry entry but the untangling stage's) whose
// entry satisfies `keep`, each family ("nlopt:") by the members `members` lists for it: a family
// has no fixed membership. Adds a test failure when the registry has a family `members` does not
// name, so a new family cannot be skipped silently.
inline std::vector<std::string> registered_optimizers(
    const std::function<bool(const optimizers::OptimizerInfo&)>& keep,
    const std::map<std::string, std::vector<std::string>>& members) {
  std::vector<std::string> names;
  for (const auto& e : optimizers::optimizer_entries()) {
    if (e.value.untangles_only || !keep(e.value)) continue;
    if (e.name.back() != ':') {
      names.push_back(e.name);
      continue;
    }
    const auto it = members.find(e.name);
    if (it == members.end()) {
      ADD_FAILURE() << "the registry's family " << e.name << " has no members listed for this test";
      continue;
    }
    names.insert(names.end(), it->second.begin(), it->second.end());
  }
  return names;
}

// Largest distance of a node from where it is in `reference`, over all nodes.
inline double largest_offset(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& reference) {
  return (points - reference).colwise().norm().maxCoeff();
}

}  // namespace hexshape::testing
