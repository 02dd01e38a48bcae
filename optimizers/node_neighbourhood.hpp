#pragma once
// What node-by-node methods (laplace, smart-laplace, worst-cg's presmoothing, newton-colour) see
// of a shape problem: each free node's edge neighbours, the nodes of a cell, the position of any
// node at an iterate x, the worst element condition and the sum of the contributions c_n among
// the cells around a free node, and the free nodes of the cells at or above a condition. A view
// over the problem's connectivity, free nodes, node map and its gather lists (free node -> cells
// of E around it), measuring cells through the problem (CellMeasure: its element objective,
// measure and target matrices); it owns nothing large. Obtained from Problem::neighbourhood()
// and valid while the problem lives; not available for a distributed problem.
#include "mesh/topology.hpp"
#include "optimizers/node_map.hpp"
#include "optimizers/problem.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <span>
#include <vector>

namespace hexshape::optimizers {

// How the problem measures one cell of E (slot: its position in E) from its coordinates xc
// (cell_coordinates.hpp layout); both +infinity when the cell is tangled (or a quad flipped).
class CellMeasure {
 public:
  virtual ~CellMeasure() = default;
  // The element condition by the problem's measure; with initial targets kappa(T)/n against
  // the cell's target.
  virtual double condition(int slot, const double* xc) const = 0;
  // c_n with its corner distortions raised to `power` (Problem::value with a power).
  virtual double contribution(int slot, const double* xc, metrics::Power power) const = 0;
};

class NodeNeighbourhood {
 public:
  virtual ~NodeNeighbourhood() = default;

  // The edge neighbours (mesh node ids) of free node i.
  virtual std::span<const int> edge_neighbors(int free_node) const = 0;
  // The mesh nodes of a cell, in the cell's corner order.
  virtual std::span<const int> cell_nodes(int cell) const = 0;
  // Any mesh node's position at x (free nodes through the node map, the others where they are).
  virtual Eigen::Vector3d position(int node, const double* x) const = 0;
  // The mean of free node i's edge neighbours' positions at x.
  Eigen::Vector3d neighbour_centroid(int free_node, const double* x) const;
  // The worst element condition (CellMeasure::condition: against the targets when the problem
  // has them) among the cells around free node i at x; +infinity when one of them is tangled.
  virtual double worst_condition_around(int free_node, const double* x) const = 0;
  // The sum of the contributions c_n (with `power`; not normalized) of the cells around free
  // node i at x: the part of F that node i moves. +infinity when one of them is tangled.
  virtual double local_value(int free_node, const double* x, metrics::Power power = {}) const = 0;
  // The free nodes (increasing) of the cells of E whose condition (CellMeasure::condition) is
  // at or above `threshold` at x, tangled cells included.
  std::vector<int> free_nodes_of_cells_above(const double* x, double threshold) const {
    return free_nodes_of_cells_above(cell_conditions(x), threshold);
  }

  // For a pass that keeps the conditions of the cells of E (by slot, their position in E) and
  // measures again only the cells around a node it moves (worst-cg's presmoothing); the values
  // are the bits the queries above compute, so such a pass decides as they would.
  // The condition of every cell of E at x, by slot (+infinity when tangled).
  virtual std::vector<double> cell_conditions(const double* x) const = 0;
  // The condition of the cell of E in `slot` at x (+infinity when tangled).
  virtual double cell_condition(int slot, const double* x) const = 0;
  // The slots of the cells around free node i, increasing, into `slots`.
  virtual void slots_around(int free_node, std::vector<int>& slots) const = 0;
  // The free nodes (increasing) of the cells whose entry of `conditions` (by slot) is not below
  // `threshold`.
  virtual std::vector<int> free_nodes_of_cells_above(const std::vector<double>& conditions, double threshold) const = 0;
};

// `points` holds the positions of the nodes that are not free (the problem's point set; its
// free columns are not read); of `topology` only the edge lists are read. `around_offsets`,
// `around`: free node i's cells of E as slot * K + corner in around[around_offsets[i] ..
// around_offsets[i + 1]), slots increasing. All are referenced, not copied.
template <int K>
std::unique_ptr<NodeNeighbourhood> make_node_neighbourhood(
    const std::vector<std::array<int, K>>& cells, const mesh::Topology<K>& topology, const Eigen::Matrix3Xd& points,
    const mesh::FreeNodes& free, const NodeMap& node_map, const std::vector<int>& active_cells,
    const std::vector<int>& around_offsets, const std::vector<int>& around, const CellMeasure& measure, int threads);

}  // namespace hexshape::optimizers
