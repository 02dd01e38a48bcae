#pragma once
// A Problem over one piece of a partitioned mesh (parallel/partition.hpp): the piece's own cells
// come first, then its ghost layer (the cells of other processes sharing a node with an own
// cell); each node is owned by exactly one process. Each process's variables are the free nodes
// it owns, so no variable is held twice, and the gradient at an owned node is complete because
// every cell around it is in the piece. F sums the own cells only; the positions of the nodes a
// process holds but does not own come from their owners once per evaluation (the halo exchange).
//
// ProcessGroup is what the optimizers need of the transport: the Reduction the minimizer uses,
// the exchange, and counters. Its MPI implementation lives with the distributed run
// (distributed_optimize.hpp), so this layer does not depend on MPI.
#include "optimizers/objective.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace hexshape::optimizers {

class ProcessGroup : public Reduction {
 public:
  bool distributed() const override { return true; }
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Overwrites the columns of the nodes this process holds but does not own with their owners'.
  virtual void exchange(Eigen::Matrix3Xd& points) const = 0;
};

struct Distribution {
  std::shared_ptr<const ProcessGroup> group;
  int own_cells = 0;                // the mesh's first own_cells cells are this process's
  std::vector<std::uint8_t> owned;  // per mesh node: this process owns it
  std::vector<int> global_node;     // per mesh node: its id in the whole mesh (node colours)
  std::vector<int> global_cell;     // per mesh cell: its id in the whole mesh (the polish's order)
};

// Per node of the piece: whether it moves anywhere, from its owner (`movable` is right for the
// nodes this process owns, all of whose cells are in the piece, and wrong near the ghost layer's
// outer faces, which look like boundary from here). One exchange.
inline std::vector<std::uint8_t> movable_anywhere(const Distribution& d, const std::vector<int>& movable_nodes, int num_points) {
  Eigen::Matrix3Xd flags = Eigen::Matrix3Xd::Zero(3, num_points);
  for (int v : movable_nodes)
    if (d.owned[v]) flags(0, v) = 1.0;
  d.group->exchange(flags);
  std::vector<std::uint8_t> out(num_points);
  for (int v = 0; v < num_points; ++v) out[v] = flags(0, v) != 0.0;
  return out;
}

}  // namespace hexshape::optimizers
