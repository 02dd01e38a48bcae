#pragma once
// The boundary of a hex mesh as the surface its boundary nodes may slide on (the real-mesh work:
// polycube, paving and CUBIT meshes whose defects sit on the boundary).
//
// Built once from the input: the boundary quads (faces used by one hex, through OpenMesh, which
// refuses a non-manifold surface), each split into two triangles along its shorter diagonal.
// An edge is a feature edge when the angle between the normals of its two quads exceeds the
// feature angle, unless one of them is folded (its normal against the mean of its neighbours':
// the boundary face of a tangled hex, a defect to repair rather than a crease to keep) or the
// edge is an edge of a tangled hex (the crease there is the fold's, too). Feature edges split the surface into patches (faces joined across non-feature
// edges) and form curves; a node where a number of feature edges other than two meet, or where
// its two feature edges turn by more than the feature angle, is a corner. So every boundary node
// is one of
//   surface  on one patch: slides on that patch's triangles (2 degrees of freedom)
//   feature  on one curve: slides along that curve's segments (1 degree of freedom)
//   corner   does not move;
//   released free in space (the nodes of tangled hexes, on request).
// Projections go to the closest point of the node's own patch or curve (CGAL AABB trees), never
// across a feature, so sharp edges stay sharp and the surface never drifts: every projection is
// onto the original surface, whatever the iterate.
#include "mesh/cell_mesh.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace hexshape::boundary {

enum class NodeKind : std::uint8_t { kInterior, kSurface, kFeature, kCorner, kReleased };

struct SurfaceModelOptions {
  // Dihedral angle (degrees, between adjacent boundary-quad normals) above which an edge is a
  // feature. Must be in (0, 180).
  double feature_angle = 35.0;
  // Boundary nodes free to leave the surface, whatever their kind (kReleased): the nodes of
  // tangled hexes, which a surface-bound move cannot always untangle (a hex with three faces on a
  // smooth part of the surface has a flat corner). Their distance to the surface is reported.
  std::vector<int> released;
};

class SurfaceModel {
 public:
  // Throws InputError when the boundary is not a closed manifold surface (an open edge, a
  // non-manifold edge or vertex) or the feature angle is out of range.
  SurfaceModel(const mesh::HexMesh& mesh, const SurfaceModelOptions& options = {});
  ~SurfaceModel();
  SurfaceModel(SurfaceModel&&) noexcept;
  SurfaceModel& operator=(SurfaceModel&&) noexcept;

  NodeKind kind(int node) const { return kinds_[node]; }
  const std::vector<NodeKind>& kinds() const { return kinds_; }
  // Patch of a surface node, curve of a feature node; -1 otherwise.
  int patch_of(int node) const { return owner_[node]; }
  int curve_of(int node) const { return owner_[node]; }

  int num_patches() const;
  int num_curves() const;
  int num_feature_edges() const { return feature_edges_; }
  int count(NodeKind k) const;
  // Length of the bounding-box diagonal of the input's points: the unit of deviations.
  double diagonal() const { return diagonal_; }

  // The closest point to p on the node's own patch (surface node) or curve (feature node); the
  // node's input position for a corner; p itself for interior and released nodes. Thread-safe.
  Eigen::Vector3d project(int node, const Eigen::Vector3d& p) const;
  // Unit tangent directions at the point of the node's patch or curve closest to p: two columns
  // (an orthonormal basis of the tangent plane) for a surface node, one for a feature node, none
  // for corners and interior nodes.
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 2> tangents(int node, const Eigen::Vector3d& p) const;
  // project() and tangents() at the projected point from one closest-point query: `normal` is
  // the unit normal of the patch's triangle there (a surface node) or the unit tangent of the
  // curve's segment (a feature node), zero for other kinds. Thread-safe.
  Eigen::Vector3d project_with_direction(int node, const Eigen::Vector3d& p, Eigen::Vector3d& direction) const;
  // Distance from p to the whole input surface (any patch). Thread-safe.
  double distance_to_surface(const Eigen::Vector3d& p) const;

 private:
  struct Trees;
  std::unique_ptr<Trees> trees_;
  std::vector<NodeKind> kinds_;
  std::vector<int> owner_;
  Eigen::Matrix3Xd input_;
  int feature_edges_ = 0;
  double diagonal_ = 1.0;
};

}  // namespace hexshape::boundary
