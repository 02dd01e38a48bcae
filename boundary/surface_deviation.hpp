#pragma once
// How far a mesh's boundary lies from another's (the field's "surface deviation" or vertex-based
// Hausdorff distance): every boundary node of `other` to the boundary surface of `reference`
// (forward) and every boundary node of `reference` to the boundary surface of `other` (backward),
// each surface its boundary quads split into triangles. The two meshes need not share nodes or
// cells (a published optimized mesh against its input). Distances are absolute in `node_distance`
// and fractions of the reference's bounding-box diagonal in the summary figures.
#include "mesh/cell_mesh.hpp"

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

}  // namespace hexshape::boundary
