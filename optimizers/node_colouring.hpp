#pragma once
// Node colours for the node-by-node passes (worst-cg's presmoothing, the scaled-Jacobian polish,
// newton-colour): no two nodes of one colour share a cell. A node's move reads and writes only
// the nodes of its cells, so the nodes of one colour move independently: in parallel (OpenMP),
// in any order, with a result that depends on neither, and, distributed, on every rank at once
// with one halo exchange per colour.
//
// mesh_node_colours colours every node of the cells (fixed ones too: the colouring is a property
// of the mesh's connectivity alone, so every process agrees on it whatever it frees) greedily in
// the order of a hash of the global node id: a node takes the smallest colour that none of the
// nodes sharing a cell with it and coming earlier has. Distributed (Jones-Plassmann), a process
// colours each node it owns once all its earlier neighbours have their colours, taking those of
// other processes from their owners by halo exchanges until every node is coloured; the colours
// are exactly those of one process colouring the whole mesh, so a distributed pass moves the
// same nodes as the single process, in the same colour steps. The hash (not the id itself)
// keeps the chains of "earlier neighbour" short, so few exchanges are needed: in id order a
// chain crosses a structured grid.
#include "optimizers/distribution.hpp"

#include <array>
#include <optional>
#include <vector>

namespace hexshape::optimizers {

struct NodeColours {
  std::vector<int> colour;  // per mesh node (-1: in no cell)
  int count = 0;            // number of colours (over all processes)
  int exchanges = 0;        // halo exchanges the distributed colouring took
};

// `distribution`: the mesh is a piece (distribution.hpp; its global_node ids, or the local ids
// when empty, and its owners); null: the whole mesh.
template <int K>
NodeColours mesh_node_colours(const std::vector<std::array<int, K>>& cells, int num_points, const Distribution* distribution);

// Colourings computed by mesh_node_colours since the process started (each costs a pass over
// every node's cells, ~0.8 s at 100^3; tests/optimizers/test_colour_passes.cpp counts them).
long node_colourings();

// One run's colouring, computed when first asked for and then handed to every pass of the run
// (worst-cg's presmoothing, the scaled-Jacobian polish): the colours depend on the connectivity
// and the distribution alone, which the passes of one run share, so it is computed once instead
// of once per pass. Asked for the colours of another mesh (another cell or point count, another
// distribution), it throws std::logic_error rather than hand out wrong colours.
class NodeColourCache {
 public:
  template <int K>
  const NodeColours& colours(const std::vector<std::array<int, K>>& cells, int num_points, const Distribution* distribution);
  bool computed() const { return colours_.has_value(); }

 private:
  std::optional<NodeColours> colours_;
  std::size_t cells_ = 0;
  int points_ = 0;
  const Distribution* distribution_ = nullptr;
};

// The nodes `nodes` (mesh ids) grouped by colour, each group in the order of `nodes`.
std::vector<std::vector<int>> group_by_colour(const std::vector<int>& nodes, const NodeColours& colours);

// Greedy colouring in index order: item i takes the smallest colour that none of the items
// for_each_neighbour(i, f) reports through f(j) (j < i already coloured; others ignored) has.
// Returns the items grouped by colour, increasing within each.
template <class ForEachNeighbour>
std::vector<std::vector<int>> greedy_colour_classes(int items, ForEachNeighbour&& for_each_neighbour) {
  std::vector<int> colour(items, -1);
  std::vector<int> seen_at;  // seen_at[c] == i: colour c is taken by a neighbour of i
  std::vector<std::vector<int>> classes;
  for (int i = 0; i < items; ++i) {
    for_each_neighbour(i, [&](int j) {
      if (colour[j] < 0) return;
      if (colour[j] >= static_cast<int>(seen_at.size())) seen_at.resize(colour[j] + 1, -1);
      seen_at[colour[j]] = i;
    });
    int c = 0;
    while (c < static_cast<int>(seen_at.size()) && seen_at[c] == i) ++c;
    colour[i] = c;
    if (c >= static_cast<int>(classes.size())) classes.resize(c + 1);
    classes[c].push_back(i);
  }
  return classes;
}

}  // namespace hexshape::optimizers
