#pragma once
// The benchmark meshes of the performance issue: the unit cube as an n x n x n structured grid
// (h = 1/n), every interior node moved by independent uniform offsets in [-0.35 h, 0.35 h] per
// coordinate with a fixed seed, an offset redrawn whenever it would tangle an adjacent hex;
// boundary nodes exactly on the faces.
#include "mesh/generators.hpp"

namespace hexshape::bench {

inline mesh::HexMesh benchmark_grid(int n, std::uint64_t seed = 1) {
  mesh::HexMesh m = mesh::structured_box(n, n, n);
  mesh::PerturbOptions options;
  options.amplitude = 0.35;
  options.seed = seed;
  mesh::perturb_free_nodes(m, options);
  return m;
}

}  // namespace hexshape::bench
