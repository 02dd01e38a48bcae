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

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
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

// What a SurfaceModel is made of, in a numbering of its own (a distributed run gathers the
// boundary of every piece into one): the boundary quads in the
// order mesh::build_topology lists them, as indices into `points`; the edges (a < b) of the
// tangled hexes; the bounding-box diagonal of the mesh.
struct BoundaryQuads {
  std::vector<std::array<int, 4>> quads;
  Eigen::Matrix3Xd points;
  std::vector<std::pair<int, int>> tangled_edges;
  double diagonal = 1.0;
  std::vector<int> node_ids;  // for messages: each point's id in the mesh (empty: its index)
};

class SurfaceModel {
 public:
  // Throws InputError when the boundary is not a closed manifold surface (an open edge, a
  // non-manifold edge or vertex) or the feature angle is out of range.
  SurfaceModel(const mesh::HexMesh& mesh, const SurfaceModelOptions& options = {});
  // The same model from the boundary alone: nodes are the indices of boundary.points. Given the
  // boundary of a mesh in its own numbering, it is the model of the constructor above.
  SurfaceModel(const BoundaryQuads& boundary, const SurfaceModelOptions& options = {});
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
  // The same with every boundary quad split along its diagonal from its first node (q0, q1, q2
  // and q0, q2, q3), as surface_deviation() measures: the distance that figure reports for a
  // node at p. Differs from distance_to_surface by at most a quad's non-planarity. Thread-safe.
  double distance_to_quads(const Eigen::Vector3d& p) const;

  // The model for another numbering of the nodes, sharing this one's patches, curves and trees:
  // node i of the copy is node nodes[i] of this one, or an interior node when nodes[i] < 0 (a
  // piece of a distributed run: its nodes in the model of the whole boundary).
  SurfaceModel renumbered(const std::vector<int>& nodes) const;
  // A copy with these nodes (boundary ones; others are ignored) released as well, sharing the trees.
  SurfaceModel with_released(const std::vector<int>& released) const;

 private:
  struct Trees;
  SurfaceModel() = default;
  // `points`: the nodes' positions (boundary.points, or the mesh's when made from one).
  void build(const BoundaryQuads& boundary, const Eigen::Matrix3Xd& points, const SurfaceModelOptions& options);
  std::shared_ptr<const Trees> trees_;
  std::vector<NodeKind> kinds_;
  std::vector<int> owner_;
  Eigen::Matrix3Xd input_;
  int feature_edges_ = 0;
  double diagonal_ = 1.0;
};

}  // namespace hexshape::boundary
