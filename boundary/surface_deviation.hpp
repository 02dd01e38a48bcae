#pragma once
// How far a mesh's boundary lies from another's (the field's "surface deviation" or vertex-based
// Hausdorff distance): every boundary node of `other` to the boundary surface of `reference`
// (forward) and every boundary node of `reference` to the boundary surface of `other` (backward),
// each surface its boundary quads split into triangles. The two meshes need not share nodes or
// cells (a published optimized mesh against its input). Distances are absolute in `node_distance`
// and fractions of the reference's bounding-box diagonal in the summary figures.
#include "mesh/cell_mesh.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace hexshape::boundary {

struct SurfaceDeviation {
  double max = 0;           // two-sided: max of the forward and backward maxima (Hausdorff)
  double mean = 0;          // mean over the forward and backward distances together
  double max_forward = 0;   // other's nodes to the reference surface
  double max_backward = 0;  // reference's nodes to other's surface
  double diagonal = 0;      // the unit of the figures above
  // Per node of `other`: its distance to the reference surface (0 for interior nodes).
  std::vector<double> node_distance;
};

// Throws InputError when either mesh has no boundary surface.
SurfaceDeviation surface_deviation(const mesh::HexMesh& reference, const mesh::HexMesh& other);

// The pieces of that measure, for a bound on it (the polish's): the distance from p to the quad
// (q0, q1, q2, q3) split into the triangles surface_deviation uses (q0 q1 q2, q0 q2 q3), the same
// bits as its figure for a point whose nearest quad that is.
double quad_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                     const Eigen::Vector3d& q3);
// For each column of `queries`, the index of its nearest quad (quads as indices into `points`,
// split that way; ties as a CGAL AABB tree over the quads in this order resolves them, the same
// for any thread count). `hints`, when given (one quad per query, e.g. the last call's answer),
// start each search there instead of at a search tree of sample points built first.
std::vector<int> nearest_quads(const Eigen::Matrix3Xd& points, const std::vector<std::array<int, 4>>& quads,
                               const Eigen::Matrix3Xd& queries, int threads, const std::vector<int>* hints = nullptr);

}  // namespace hexshape::boundary
