#pragma once
// What every fuzz target checks about a reader's result: the guarantees the rest of hexshape
// relies on (indices in range, no repeated node, finite coordinates, one flag per point or
// none), then the topology built from it, as a user's mesh would be. A rejected input must
// come as one InputError line. A broken guarantee aborts, which libFuzzer reports.
#include "mesh/error.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/topology.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace hexshape::fuzz {

[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "fuzz check failed: %s\n", what);
  std::abort();
}

template <std::size_t K>
void check_cells(const std::vector<std::array<int, K>>& cells, Eigen::Index points) {
  for (const auto& cell : cells)
    for (std::size_t i = 0; i < K; ++i) {
      if (cell[i] < 0 || cell[i] >= points) broken("node index out of range");
      for (std::size_t j = i + 1; j < K; ++j)
        if (cell[i] == cell[j]) broken("a cell uses a node twice");
    }
}

inline void check(const mesh::MeshFile& file) {
  if (!file.points.allFinite()) broken("a coordinate is not finite");
  if (!file.fixed.empty() && file.fixed.size() != static_cast<std::size_t>(file.points.cols()))
    broken("fixed flags do not match the points");
  check_cells(file.hexes, file.points.cols());
  check_cells(file.quads, file.points.cols());
  // Consumers build the topology first; keep it cheap for large inputs.
  if (file.hexes.size() + file.quads.size() < 4096) {
    if (!file.hexes.empty()) {
      mesh::HexMesh m;
      m.points = file.points;
      m.cells = file.hexes;
      m.fixed = file.fixed;
      (void)mesh::free_nodes(m, mesh::build_topology(m));
    }
    if (!file.quads.empty()) {
      mesh::QuadMesh m;
      m.points = file.points;
      m.cells = file.quads;
      (void)mesh::build_topology(m);
    }
  }
}

template <class Parse>
int run(Parse parse, const std::uint8_t* data, std::size_t size) {
  try {
    check(parse(std::string(reinterpret_cast<const char*>(data), size)));
  } catch (const InputError& e) {
    if (std::strchr(e.what(), '\n') != nullptr) broken("an error message spans several lines");
    if (std::strncmp(e.what(), "fuzz", 4) != 0) broken("an error message does not name the file");
  }
  return 0;
}

}  // namespace hexshape::fuzz
