#pragma once
// From the optimizer's variables to node positions: every free node has three variables; an
// interior node sits at them, a sliding boundary node (`--boundary slide`) at their closest point
// on its own patch or feature curve of the input's boundary surface (boundary/surface_model.hpp).
// Whatever point an optimizer tries, the boundary is on the original surface, so it never drifts,
// and features stay where they were (corners are not free at all).
//
// The objective is then F(positions(x)); its gradient with respect to a sliding node's variables
// is the position gradient projected onto the tangent space at the node's position (the plane of
// its patch's triangle, the line of its curve's segment): the projection's Jacobian there. The
// normal component of a sliding node's variables therefore never changes F or its gradient.
#include "boundary/surface_model.hpp"
#include "mesh/topology.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace hexshape::optimizers {

// The nodes an optimizer may move: used, not fixed, and not on the boundary; with a surface
// (made from this mesh) also the boundary nodes that slide on it, all but its corners. Throws
// InputError for a surface of another mesh, and for a quad mesh with a surface (a quad mesh is a
// surface itself: its boundary stays fixed).
template <int K>
mesh::FreeNodes movable_nodes(const mesh::CellMesh<K>& mesh, const mesh::Topology<K>& topology,
                              const boundary::SurfaceModel* surface);

class NodeMap {
 public:
  NodeMap() = default;  // no sliding node: positions are the variables
  NodeMap(std::shared_ptr<const boundary::SurfaceModel> surface, const mesh::FreeNodes& free);

  bool sliding() const { return !slide_index_.empty(); }
  int num_sliding() const { return static_cast<int>(sliding_.size()); }

  // Free node i's position at x.
  Eigen::Vector3d position(int i, const double* x) const;
  // Free node i's position at x with variable 3 i + d moved by h (a finite-difference shift).
  Eigen::Vector3d shifted_position(int i, const double* x, int d, double h) const;
  // Writes every free node's position at x into `points` and keeps the sliding nodes' tangent
  // spaces there for project_gradient.
  void place(const double* x, const mesh::FreeNodes& free, Eigen::Matrix3Xd& points, int threads, bool parallel);
  // g (3 per free node, the position gradient) becomes the gradient of F(positions(x)) for the x
  // of the last place().
  void project_gradient(double* g) const;

 private:
  std::shared_ptr<const boundary::SurfaceModel> surface_;
  std::vector<int> slide_index_;  // per free node: index in sliding_, or -1
  std::vector<int> sliding_;      // free node index of each sliding node
  std::vector<int> node_;         // its mesh node
  Eigen::Matrix3Xd direction_;    // surface: the unit normal (P = I - n n^T); feature: the unit tangent (P = t t^T)
};

}  // namespace hexshape::optimizers
