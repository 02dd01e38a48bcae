#pragma once
// The corner neighbours of the paper's Table I and the corner determinants built from them.
// Corner k of a hex has the corner matrix A_k = [x_a - x_k | x_b - x_k | x_c - x_k] with
// (a, b, c) = kHexCornerNeighbors[k]; a quad corner k has edges to (k+1)%4 and (k+3)%4.
// An element is tangled when some corner determinant is <= 0 (paper, Section 2).
#include "mesh/cell_mesh.hpp"

#include <Eigen/Core>

namespace hexshape::mesh {

inline constexpr int kHexCornerNeighbors[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                                  {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
inline constexpr int kQuadCornerNeighbors[4][2] = {{1, 3}, {2, 0}, {3, 1}, {0, 2}};

// The 12 edges of a hex and the 4 of a quad, as pairs of local corners.
inline constexpr int kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                         {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
inline constexpr int kQuadEdges[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};

// Faces with outward normals (right-hand rule) for a hex with positive corner determinants.
inline constexpr int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                        {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

// The unit normal of a quad's "own plane": the direction of the cross product of its diagonals,
// (x2 - x0) x (x3 - x1), which is also the normal of the plane through its principal axes.
// Returns the zero vector for a degenerate quad.
Eigen::Vector3d quad_normal(const Eigen::Matrix<double, 3, 4>& x);

// Corner determinants: det A_k for a hex; for a quad, (e1 x e2) . n with n = quad_normal.
std::array<double, 8> hex_corner_determinants(const Eigen::Matrix<double, 3, 8>& x);
std::array<double, 4> quad_corner_determinants(const Eigen::Matrix<double, 3, 4>& x);

// Gather one cell's corner coordinates into a 3 x K block.
template <int K>
Eigen::Matrix<double, 3, K> cell_points(const CellMesh<K>& mesh, int cell) {
  Eigen::Matrix<double, 3, K> x;
  for (int k = 0; k < K; ++k) x.col(k) = mesh.points.col(mesh.cells[cell][k]);
  return x;
}

bool cell_tangled(const Eigen::Matrix<double, 3, 8>& x);
bool cell_tangled(const Eigen::Matrix<double, 3, 4>& x);

}  // namespace hexshape::mesh
