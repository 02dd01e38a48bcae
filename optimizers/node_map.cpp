#include "optimizers/node_map.hpp"

#include "mesh/error.hpp"

#include <Eigen/Geometry>

namespace hexshape::optimizers {

using boundary::NodeKind;

template <int K>
mesh::FreeNodes movable_nodes(const mesh::CellMesh<K>& mesh, const mesh::Topology<K>& topology,
                              const boundary::SurfaceModel* surface) {
  if (!surface) return mesh::free_nodes(mesh, topology);
  if (K == 4) throw InputError("boundary slide: a quad mesh is a surface itself; its boundary stays fixed (use a hex mesh)");
  if (surface->kinds().size() != static_cast<std::size_t>(mesh.num_points()))
    throw InputError("boundary slide: the surface was made from another mesh");
  mesh::FreeNodes free;
  free.index.assign(mesh.num_points(), -1);
  for (int v = 0; v < mesh.num_points(); ++v) {
    const bool used = topology.node_offsets[v + 1] > topology.node_offsets[v];
    const bool fixed = mesh.has_fixed() && mesh.fixed[v] != 0;
    if (used && !fixed && surface->kind(v) != NodeKind::kCorner) {
      free.index[v] = free.size();
      free.nodes.push_back(v);
    }
  }
  return free;
}

template mesh::FreeNodes movable_nodes(const mesh::CellMesh<8>&, const mesh::Topology<8>&, const boundary::SurfaceModel*);
template mesh::FreeNodes movable_nodes(const mesh::CellMesh<4>&, const mesh::Topology<4>&, const boundary::SurfaceModel*);

NodeMap::NodeMap(std::shared_ptr<const boundary::SurfaceModel> surface, const mesh::FreeNodes& free)
    : surface_(std::move(surface)) {
  if (!surface_) return;
  slide_index_.assign(free.size(), -1);
  for (int i = 0; i < free.size(); ++i) {
    const NodeKind k = surface_->kind(free.nodes[i]);
    if (k != NodeKind::kSurface && k != NodeKind::kFeature) continue;
    slide_index_[i] = static_cast<int>(sliding_.size());
    sliding_.push_back(i);
    node_.push_back(free.nodes[i]);
  }
  if (sliding_.empty()) slide_index_.clear();
  direction_.setZero(3, static_cast<Eigen::Index>(sliding_.size()));
}

Eigen::Vector3d NodeMap::position(int i, const double* x) const {
  const Eigen::Vector3d p(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
  if (slide_index_.empty() || slide_index_[i] < 0) return p;
  return surface_->project(node_[slide_index_[i]], p);
}

Eigen::Vector3d NodeMap::shifted_position(int i, const double* x, int d, double h) const {
  Eigen::Vector3d p(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
  p[d] += h;
  if (slide_index_.empty() || slide_index_[i] < 0) return p;
  return surface_->project(node_[slide_index_[i]], p);
}

void NodeMap::place(const double* x, const mesh::FreeNodes& free, Eigen::Matrix3Xd& points, int threads, bool parallel) {
  const int nf = free.size();
  if (slide_index_.empty()) {
#pragma omp parallel for schedule(static) num_threads(threads) if (parallel)
    for (int i = 0; i < nf; ++i) points.col(free.nodes[i]) = Eigen::Map<const Eigen::Vector3d>(x + 3 * i);
    return;
  }
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
  for (int i = 0; i < nf; ++i) {
    const Eigen::Vector3d p(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    const int s = slide_index_[i];
    if (s < 0) {
      points.col(free.nodes[i]) = p;
      continue;
    }
    // One query for the point and its triangle or segment (the tangent space at the projection).
    Eigen::Vector3d u;
    points.col(free.nodes[i]) = surface_->project_with_direction(node_[s], p, u);
    direction_.col(s) = u;
  }
}

void NodeMap::project_gradient(double* g) const {
  const int n = num_sliding();
  for (int s = 0; s < n; ++s) {
    Eigen::Map<Eigen::Vector3d> gi(g + 3 * sliding_[s]);
    const Eigen::Vector3d u = direction_.col(s);
    if (surface_->kind(node_[s]) == NodeKind::kSurface) gi -= u.dot(gi) * u;
    else gi = u.dot(gi) * u;
  }
}

}  // namespace hexshape::optimizers
