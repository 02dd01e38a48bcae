#pragma once
// Meshes made from parameters: structured boxes and rectangles, and a seeded perturbation of the
// free nodes that never tangles an element. Randomness comes only from the seed (SplitMix64, so
// the same seed gives the same mesh on every platform).
#include "mesh/cell_mesh.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace hexshape::mesh {

// nx x ny x nz hexes filling [lo, hi]; node (i, j, k) has id i + (nx+1) (j + (ny+1) k).
HexMesh structured_box(int nx, int ny, int nz, const Eigen::Vector3d& lo = Eigen::Vector3d::Zero(),
                       const Eigen::Vector3d& hi = Eigen::Vector3d::Ones());
// nx x ny quads filling [lo, hi] in the z = 0 plane.
QuadMesh structured_rectangle(int nx, int ny, const Eigen::Vector2d& lo = Eigen::Vector2d::Zero(),
                              const Eigen::Vector2d& hi = Eigen::Vector2d::Ones());

struct PerturbOptions {
  // Each coordinate of a free node moves by a uniform offset in [-a h, a h], h the shortest edge
  // at that node in the unperturbed mesh.
  double amplitude = 0.3;
  std::uint64_t seed = 1;
  // An offset that would make a corner determinant <= 0 is redrawn this many times before the
  // node is left where it is.
  int max_redraws = 100;
  // Quads stay in their plane: the offset has no component along the mesh normal.
  bool planar = true;
};

struct PerturbReport {
  int moved = 0;       // nodes that moved
  int redraws = 0;     // offsets redrawn because they would tangle
  int left_alone = 0;  // nodes left unmoved after max_redraws
};

// Nodes are visited in increasing id; each move is checked against the current positions of its
// neighbours, so the result is never tangled when the input was not.
template <int K>
PerturbReport perturb_free_nodes(CellMesh<K>& mesh, const PerturbOptions& options);

// SplitMix64: a tiny, well-mixed generator whose output is the same everywhere.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

}  // namespace hexshape::mesh
