#pragma once
// What node-by-node methods (laplace, smart-laplace, worst-cg's presmoothing) see of a shape
// problem: each free node's edge neighbours, the position of any node at an iterate x, the worst
// element condition among the cells around a free node, and the free nodes of the cells at or
// above a condition. A view over the problem's connectivity, free nodes and node map (it owns
// only the list of cells around each free node), obtained from Problem::neighbourhood() and
// valid while the problem lives.
#include "mesh/topology.hpp"
#include "optimizers/node_map.hpp"
#include "optimizers/problem.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <span>
#include <vector>

namespace hexshape::optimizers {

class NodeNeighbourhood {
 public:
  virtual ~NodeNeighbourhood() = default;

  // The edge neighbours (mesh node ids) of free node i.
  virtual std::span<const int> edge_neighbors(int free_node) const = 0;
  // Any mesh node's position at x (free nodes through the node map, the others where they are).
  virtual Eigen::Vector3d position(int node, const double* x) const = 0;
  // The mean of free node i's edge neighbours' positions at x.
  Eigen::Vector3d neighbour_centroid(int free_node, const double* x) const;
  // The worst element condition (by the problem's measure) among the cells around free node i
  // at x; +infinity when one of them is tangled.
  virtual double worst_condition_around(int free_node, const double* x) const = 0;
  // The free nodes (increasing) of the cells of E whose condition is at or above `threshold` at
  // x, tangled cells included.
  virtual std::vector<int> free_nodes_of_cells_above(const double* x, double threshold) const = 0;
};

// `points` holds the positions of the nodes that are not free (the problem's point set; its
// free columns are not read). `reference_normals`: quads only, each cell of E's starting normal
// (cell_coordinates.hpp), in the order of `active_cells`.
template <int K>
std::unique_ptr<NodeNeighbourhood> make_node_neighbourhood(
    const std::vector<std::array<int, K>>& cells, const mesh::Topology<K>& topology, const Eigen::Matrix3Xd& points,
    const mesh::FreeNodes& free, const NodeMap& node_map, const std::vector<int>& active_cells,
    const std::vector<Eigen::Vector3d>& reference_normals, ElementMeasure measure, int threads);

}  // namespace hexshape::optimizers
