#pragma once
// Meshes for the untangling tests: perturbed grids that tangle (no redraw, unlike
// mesh::perturb_free_nodes), and meshes that no interior node placement can untangle.
#include "mesh/generators.hpp"
#include "mesh/topology.hpp"

#include <Eigen/Geometry>

#include <cstdint>

namespace hexshape::testing {

// Every free node of a grid with spacing h moves by a uniform offset in [-a h, a h] per
// coordinate (in the grid's plane for quads), whether or not that tangles a cell.
template <int K>
void perturb_tangling(mesh::CellMesh<K>& m, double a, double h, std::uint64_t seed) {
  const auto topology = mesh::build_topology(m);
  const auto free = mesh::free_nodes(m, topology);
  mesh::SplitMix64 rng(seed);
  for (int v : free.nodes)
    for (int d = 0; d < (K == 8 ? 3 : 2); ++d) m.points(d, v) += rng.uniform(-a * h, a * h);
}

inline mesh::HexMesh tangled_box(int n, double a, std::uint64_t seed) {
  mesh::HexMesh m = mesh::structured_box(n, n, n);
  perturb_tangling(m, a, 1.0 / n, seed);
  return m;
}

inline mesh::QuadMesh tangled_rectangle(int n, double a, std::uint64_t seed) {
  mesh::QuadMesh m = mesh::structured_rectangle(n, n);
  perturb_tangling(m, a, 1.0 / n, seed);
  return m;
}

// A 2 x 2 x 2 box whose boundary is mirrored (x -> 1 - x) while the interior node stays: every
// cell is inverted, and each has corners made of boundary nodes only, so no movement of the one
// free node can help.
inline mesh::HexMesh mirrored_boundary_box() {
  mesh::HexMesh m = mesh::structured_box(2, 2, 2);
  const int centre = 1 + 3 * (1 + 3 * 1);
  for (int v = 0; v < m.num_points(); ++v)
    if (v != centre) m.points(0, v) = 1.0 - m.points(0, v);
  return m;
}

// A 2 x 2 quad mesh on [-1, 1]^2 whose bottom mid-side node is moved up to y = 0.5 and top
// mid-side node down to y = -0.5: the boundary crosses itself. Every corner determinant made of
// boundary nodes only is still positive (so nothing is stuck a priori), but the bottom quads
// need the centre above y = 0.5 and the top quads need it below y = -0.5:
//   bottom mid-side corners: -1.5 cx + cy - 0.5 > 0 and 1.5 cx + cy - 0.5 > 0  =>  cy > 0.5,
//   top mid-side corners, by symmetry                                          =>  cy < -0.5.
inline mesh::QuadMesh crossed_boundary_quads() {
  mesh::QuadMesh m = mesh::structured_rectangle(2, 2, {-1.0, -1.0}, {1.0, 1.0});
  m.points(1, 1) = 0.5;   // bottom mid-side (0, -1)
  m.points(1, 7) = -0.5;  // top mid-side (0, 1)
  return m;
}

}  // namespace hexshape::testing
