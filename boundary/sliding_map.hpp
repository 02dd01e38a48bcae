#pragma once
// The optimizer's variables for boundary nodes that slide: a surface node has two (offsets along
// an orthonormal basis of its patch's tangent plane), a feature node one (along its curve), a
// corner none. From a base point set (rebase, at each accepted iterate), the variables u map to
//   x_node = project_node(base_node + T_node u_node)
// onto the node's own patch or curve of the input surface (SurfaceModel), so an iterate is always
// on the original surface. The projection's Jacobian at the base is the tangent projector, which
// leaves T unchanged, so dF/du = T^T dF/dx_node exactly at u = 0 (and on each flat triangle).
#include "boundary/surface_model.hpp"

#include <Eigen/Core>

#include <vector>

namespace hexshape::boundary {

class SlidingMap {
 public:
  // `nodes`: the boundary nodes that may move (not fixed); corners among them get no variable.
  SlidingMap(const SurfaceModel& model, const std::vector<int>& nodes);

  int num_variables() const { return static_cast<int>(offset_.back()); }
  // The sliding nodes (corners excluded) and where each one's variables start.
  const std::vector<int>& nodes() const { return nodes_; }
  int offset(int i) const { return offset_[i]; }
  int dofs(int i) const { return offset_[i + 1] - offset_[i]; }

  // Takes the sliding nodes' positions in `points` as the base and recomputes their tangents.
  void rebase(const Eigen::Matrix3Xd& points);
  // Writes the sliding nodes' positions for variables u into `points`. Thread-safe.
  void apply(const double* u, Eigen::Matrix3Xd& points) const;
  // g_u = T^T dF/dx for each sliding node, from the gradient with respect to every node position.
  void pull_back(const Eigen::Matrix3Xd& node_gradient, double* g_u) const;

 private:
  const SurfaceModel& model_;
  std::vector<int> nodes_;
  std::vector<int> offset_;
  Eigen::Matrix3Xd base_;     // one column per sliding node
  Eigen::Matrix3Xd tangent_;  // two columns per sliding node (the second unused on curves)
};

}  // namespace hexshape::boundary
