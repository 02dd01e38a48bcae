#include "boundary/sliding_map.hpp"

namespace hexshape::boundary {

SlidingMap::SlidingMap(const SurfaceModel& model, const std::vector<int>& nodes) : model_(model) {
  offset_.push_back(0);
  for (int v : nodes) {
    const NodeKind k = model.kind(v);
    if (k != NodeKind::kSurface && k != NodeKind::kFeature) continue;
    nodes_.push_back(v);
    offset_.push_back(offset_.back() + (k == NodeKind::kSurface ? 2 : 1));
  }
  base_.resize(3, static_cast<Eigen::Index>(nodes_.size()));
  tangent_.setZero(3, 2 * static_cast<Eigen::Index>(nodes_.size()));
}

void SlidingMap::rebase(const Eigen::Matrix3Xd& points) {
  const auto n = static_cast<std::ptrdiff_t>(nodes_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    base_.col(i) = points.col(nodes_[i]);
    const auto t = model_.tangents(nodes_[i], base_.col(i));
    for (int c = 0; c < t.cols(); ++c) tangent_.col(2 * i + c) = t.col(c);
  }
}

void SlidingMap::apply(const double* u, Eigen::Matrix3Xd& points) const {
  const auto n = static_cast<std::ptrdiff_t>(nodes_.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    Eigen::Vector3d p = base_.col(i);
    for (int c = 0; c < dofs(static_cast<int>(i)); ++c) p += u[offset_[i] + c] * tangent_.col(2 * i + c);
    points.col(nodes_[i]) = model_.project(nodes_[i], p);
  }
}

void SlidingMap::pull_back(const Eigen::Matrix3Xd& node_gradient, double* g_u) const {
  const auto n = static_cast<std::ptrdiff_t>(nodes_.size());
  for (std::ptrdiff_t i = 0; i < n; ++i)
    for (int c = 0; c < dofs(static_cast<int>(i)); ++c)
      g_u[offset_[i] + c] = tangent_.col(2 * i + c).dot(node_gradient.col(nodes_[i]));
}

}  // namespace hexshape::boundary
