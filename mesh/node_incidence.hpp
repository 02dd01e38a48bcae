#pragma once
// Node -> (cell, local corner) incidence of a cell list, filled in cell order so that each node's
// cells are increasing: entries offsets[v] .. offsets[v+1]-1. The first part of build_topology
// (topology.hpp), alone for what needs only this (node colouring).
#include <array>
#include <cstdint>
#include <vector>

namespace hexshape::mesh {

struct NodeIncidence {
  std::vector<int> offsets, cells;
  std::vector<std::uint8_t> corners;
};

template <int K>
NodeIncidence node_incidence(const std::vector<std::array<int, K>>& cells, int num_points) {
  NodeIncidence in;
  in.offsets.assign(num_points + 1, 0);
  for (const auto& cell : cells)
    for (int v : cell) ++in.offsets[v + 1];
  for (int v = 0; v < num_points; ++v) in.offsets[v + 1] += in.offsets[v];
  in.cells.resize(in.offsets[num_points]);
  in.corners.resize(in.offsets[num_points]);
  std::vector<int> fill(in.offsets.begin(), in.offsets.end() - 1);
  for (int c = 0; c < static_cast<int>(cells.size()); ++c)
    for (int k = 0; k < K; ++k) {
      const int slot = fill[cells[c][k]]++;
      in.cells[slot] = c;
      in.corners[slot] = static_cast<std::uint8_t>(k);
    }
  return in;
}

}  // namespace hexshape::mesh
