#include "boundary/surface_model.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "mesh/openmesh_bridge.hpp"
#include "mesh/topology.hpp"

#include <Eigen/Geometry>

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <string>
#include <utility>

namespace hexshape::boundary {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangles = std::vector<Kernel::Triangle_3>;
using Segments = std::vector<Kernel::Segment_3>;
using TrianglePrimitive = CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>;
using SegmentPrimitive = CGAL::AABB_segment_primitive<Kernel, Segments::const_iterator>;
using TriangleTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, TrianglePrimitive>>;
using SegmentTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, SegmentPrimitive>>;

Point to_point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
Eigen::Vector3d to_vector(const Point& p) { return {p.x(), p.y(), p.z()}; }

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

// Consecutive labels 0..n-1 for the sets' roots, in order of first appearance.
std::vector<int> label_sets(DisjointSets& sets, const std::vector<int>& members, int* count) {
  std::vector<int> label(sets.parent.size(), -1), out(sets.parent.size(), -1);
  *count = 0;
  for (int m : members) {
    const int root = sets.find(m);
    if (label[root] < 0) label[root] = (*count)++;
    out[m] = label[root];
  }
  return out;
}

}  // namespace

struct SurfaceModel::Trees {
  // Each patch's triangles and curve's segments live in their own vector, which the tree points
  // into: built once, never resized.
  struct Patch {
    Triangles triangles;
    TriangleTree tree;
  };
  struct Curve {
    Segments segments;
    SegmentTree tree;
  };
  std::vector<std::unique_ptr<Patch>> patches;
  std::vector<std::unique_ptr<Curve>> curves;
  Triangles all;
  TriangleTree whole;
  Triangles split_at_first;  // each quad as surface_deviation splits it
  TriangleTree as_measured;
};

SurfaceModel::SurfaceModel(SurfaceModel&&) noexcept = default;
SurfaceModel& SurfaceModel::operator=(SurfaceModel&&) noexcept = default;
SurfaceModel::~SurfaceModel() = default;

SurfaceModel::SurfaceModel(const mesh::HexMesh& mesh, const SurfaceModelOptions& options) {
  if (!(options.feature_angle > 0.0 && options.feature_angle < 180.0))
    throw InputError("feature angle: expected degrees in (0, 180), got " + std::to_string(options.feature_angle));
  BoundaryQuads boundary;
  boundary.quads = mesh::build_topology(mesh).boundary_faces;
  // The edges of tangled hexes are no features (build()). (On armadillo_in, 249 of the 672
  // corners the dihedral angle finds belong to tangled hexes, which pinned them.)
  for (int c = 0; c < mesh.num_cells(); ++c) {
    if (!mesh::cell_tangled(mesh::cell_points(mesh, c))) continue;
    for (const auto& e : mesh::kHexEdges) {
      const int a = mesh.cells[c][e[0]], b = mesh.cells[c][e[1]];
      boundary.tangled_edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  const Eigen::Vector3d lo = mesh.points.rowwise().minCoeff(), hi = mesh.points.rowwise().maxCoeff();
  boundary.diagonal = std::max((hi - lo).norm(), 1e-300);
  build(boundary, mesh.points, options);
}

SurfaceModel::SurfaceModel(const BoundaryQuads& boundary, const SurfaceModelOptions& options) {
  build(boundary, boundary.points, options);
}

void SurfaceModel::build(const BoundaryQuads& boundary, const Eigen::Matrix3Xd& points, const SurfaceModelOptions& options) {
  const int num_nodes = static_cast<int>(points.cols());
  if (!(options.feature_angle > 0.0 && options.feature_angle < 180.0))
    throw InputError("feature angle: expected degrees in (0, 180), got " + std::to_string(options.feature_angle));
  const auto trees = std::make_shared<Trees>();
  // The boundary quads as an OpenMesh surface, its vertices in the order the quads first use
  // them (as mesh::boundary_surface makes it), which refuses a non-manifold surface.
  std::vector<int> ids;
  mesh::SurfaceMesh surface;
  {
    std::vector<mesh::SurfaceMesh::VertexHandle> handles(num_nodes);
    for (const auto& q : boundary.quads)
      for (int v : q)
        if (!handles[v].is_valid()) {
          handles[v] = surface.add_vertex(mesh::SurfaceMesh::Point(points(0, v), points(1, v), points(2, v)));
          ids.push_back(v);
        }
    const bool err = ::omerr().is_enabled();
    ::omerr().disable();
    std::size_t rejected = 0;
    for (const auto& q : boundary.quads)
      rejected += !surface.add_face({handles[q[0]], handles[q[1]], handles[q[2]], handles[q[3]]}).is_valid();
    if (err) ::omerr().enable();
    if (rejected > 0)
      throw InputError("the boundary surface is not manifold: OpenMesh rejected " + std::to_string(rejected) + " of " +
                       std::to_string(boundary.quads.size()) + " boundary faces");
  }
  diagonal_ = boundary.diagonal;
  // Messages name nodes as the mesh does.
  const auto name = [&](int v) { return std::to_string(boundary.node_ids.empty() ? v : boundary.node_ids[v]); };
  if (surface.n_faces() == 0) throw InputError("the mesh has no boundary surface to slide on");
  for (auto h : surface.halfedges())
    if (surface.is_boundary(h))
      throw InputError("the boundary surface is not closed: edge " + name(ids[surface.from_vertex_handle(h).idx()]) +
                       "-" + name(ids[surface.to_vertex_handle(h).idx()]) + " has one boundary face");
  for (auto v : surface.vertices())
    if (!surface.is_manifold(v))
      throw InputError("the boundary surface is not manifold at node " + name(ids[v.idx()]));

  // Quads as mesh node ids, and their normals (vector area: the cross product of the diagonals).
  const int nf = static_cast<int>(surface.n_faces());
  std::vector<std::array<int, 4>> quads(nf);
  std::vector<Eigen::Vector3d> normals(nf);
  for (auto f : surface.faces()) {
    int k = 0;
    for (auto v : surface.fv_range(f)) quads[f.idx()][k++] = ids[v.idx()];
    const auto& q = quads[f.idx()];
    const Eigen::Vector3d n = (points.col(q[2]) - points.col(q[0])).cross(points.col(q[3]) - points.col(q[1]));
    normals[f.idx()] = n.norm() > 0 ? n.normalized() : n;
  }

  // A folded face (its normal against those of the faces around it: the boundary face of a
  // tangled hex) is a defect to repair, not a crease of the shape: its edges are no features.
  std::vector<std::uint8_t> folded(nf, 0);
  for (auto f : surface.faces()) {
    Eigen::Vector3d around = Eigen::Vector3d::Zero();
    for (auto g : surface.ff_range(f)) around += normals[g.idx()];
    folded[f.idx()] = normals[f.idx()].dot(around) < 0.0;
  }
  // Likewise an edge of a tangled hex: the crease there is the fold's.
  std::set<std::pair<int, int>> tangled_edges(boundary.tangled_edges.begin(), boundary.tangled_edges.end());
  const double cos_feature = std::cos(options.feature_angle * M_PI / 180.0);
  const int ne = static_cast<int>(surface.n_edges());
  std::vector<std::uint8_t> feature(ne, 0);
  DisjointSets face_sets(nf);
  for (auto e : surface.edges()) {
    const auto h = surface.halfedge_handle(e, 0);
    const int f0 = surface.face_handle(h).idx();
    const int f1 = surface.face_handle(surface.halfedge_handle(e, 1)).idx();
    const int a = ids[surface.from_vertex_handle(h).idx()], b = ids[surface.to_vertex_handle(h).idx()];
    const bool defect = folded[f0] || folded[f1] || tangled_edges.count({std::min(a, b), std::max(a, b)}) > 0;
    if (!defect && normals[f0].dot(normals[f1]) < cos_feature) {
      feature[e.idx()] = 1;
      ++feature_edges_;
    } else {
      face_sets.join(f0, f1);
    }
  }
  std::vector<int> all_faces(nf);
  std::iota(all_faces.begin(), all_faces.end(), 0);
  int num_patches = 0;
  const std::vector<int> patch = label_sets(face_sets, all_faces, &num_patches);

  // Node kinds: corners where the feature edges do not continue one curve.
  kinds_.assign(num_nodes, NodeKind::kInterior);
  owner_.assign(num_nodes, -1);
  for (auto v : surface.vertices()) {
    std::vector<int> around;
    for (auto e : surface.ve_range(v))
      if (feature[e.idx()]) around.push_back(e.idx());
    const int node = ids[v.idx()];
    if (around.empty()) {
      kinds_[node] = NodeKind::kSurface;
      owner_[node] = patch[surface.face_handle(surface.halfedge_handle(v)).idx()];
      continue;
    }
    bool corner = around.size() != 2;
    if (!corner) {
      Eigen::Vector3d d[2];
      for (int k = 0; k < 2; ++k) {
        const auto h = surface.halfedge_handle(surface.edge_handle(around[k]), 0);
        const auto other = surface.from_vertex_handle(h) == v ? surface.to_vertex_handle(h) : surface.from_vertex_handle(h);
        d[k] = (points.col(ids[other.idx()]) - points.col(node)).normalized();
      }
      corner = (-d[0]).dot(d[1]) < cos_feature;  // the curve turns by more than the feature angle
    }
    kinds_[node] = corner ? NodeKind::kCorner : NodeKind::kFeature;
  }

  // Curves: feature edges joined at feature (non-corner) nodes.
  std::vector<int> feature_ids;
  DisjointSets edge_sets(ne);
  std::vector<int> first_edge_at(num_nodes, -1);
  for (auto e : surface.edges()) {
    if (!feature[e.idx()]) continue;
    feature_ids.push_back(e.idx());
    const auto h = surface.halfedge_handle(e, 0);
    for (auto v : {surface.from_vertex_handle(h), surface.to_vertex_handle(h)}) {
      const int node = ids[v.idx()];
      if (kinds_[node] != NodeKind::kFeature) continue;
      if (first_edge_at[node] < 0) first_edge_at[node] = e.idx();
      else edge_sets.join(first_edge_at[node], e.idx());
    }
  }
  int num_curves = 0;
  const std::vector<int> curve = label_sets(edge_sets, feature_ids, &num_curves);
  for (int node = 0; node < num_nodes; ++node)
    if (kinds_[node] == NodeKind::kFeature) owner_[node] = curve[first_edge_at[node]];
  for (int node : options.released)
    if (node >= 0 && node < num_nodes && kinds_[node] != NodeKind::kInterior) {
      kinds_[node] = NodeKind::kReleased;
      owner_[node] = -1;
    }

  // Trees: a patch's triangles (each quad split along its shorter diagonal), a curve's segments.
  trees->patches.resize(num_patches);
  for (auto& p : trees->patches) p = std::make_unique<Trees::Patch>();
  trees->curves.resize(num_curves);
  for (auto& c : trees->curves) c = std::make_unique<Trees::Curve>();
  auto at = [&](int node) { return to_point(points.col(node)); };
  for (int f = 0; f < nf; ++f) {
    const auto& q = quads[f];
    const bool split02 = (points.col(q[2]) - points.col(q[0])).squaredNorm() <=
                         (points.col(q[3]) - points.col(q[1])).squaredNorm();
    Triangles& t = trees->patches[patch[f]]->triangles;
    if (split02) {
      t.emplace_back(at(q[0]), at(q[1]), at(q[2]));
      t.emplace_back(at(q[0]), at(q[2]), at(q[3]));
    } else {
      t.emplace_back(at(q[1]), at(q[2]), at(q[3]));
      t.emplace_back(at(q[1]), at(q[3]), at(q[0]));
    }
    trees->all.insert(trees->all.end(), t.end() - 2, t.end());
    trees->split_at_first.emplace_back(at(q[0]), at(q[1]), at(q[2]));
    trees->split_at_first.emplace_back(at(q[0]), at(q[2]), at(q[3]));
  }
  for (int e : feature_ids) {
    const auto h = surface.halfedge_handle(surface.edge_handle(e), 0);
    trees->curves[curve[e]]->segments.emplace_back(at(ids[surface.from_vertex_handle(h).idx()]),
                                                    at(ids[surface.to_vertex_handle(h).idx()]));
  }
  // Built and accelerated now: queries from several threads must not trigger a lazy build.
  for (auto& p : trees->patches) {
    p->tree.insert(p->triangles.cbegin(), p->triangles.cend());
    p->tree.build();
    p->tree.accelerate_distance_queries();
  }
  for (auto& c : trees->curves) {
    c->tree.insert(c->segments.cbegin(), c->segments.cend());
    c->tree.build();
    c->tree.accelerate_distance_queries();
  }
  trees->whole.insert(trees->all.cbegin(), trees->all.cend());
  trees->whole.build();
  trees->whole.accelerate_distance_queries();
  trees->as_measured.insert(trees->split_at_first.cbegin(), trees->split_at_first.cend());
  trees->as_measured.build();
  trees->as_measured.accelerate_distance_queries();
  trees_ = trees;
  input_ = points;
}

SurfaceModel SurfaceModel::renumbered(const std::vector<int>& nodes) const {
  SurfaceModel m;
  m.trees_ = trees_;
  m.feature_edges_ = feature_edges_;
  m.diagonal_ = diagonal_;
  const int n = static_cast<int>(nodes.size());
  m.kinds_.assign(n, NodeKind::kInterior);
  m.owner_.assign(n, -1);
  m.input_.setZero(3, n);
  for (int i = 0; i < n; ++i) {
    const int v = nodes[i];
    if (v < 0) continue;
    m.kinds_[i] = kinds_[v];
    m.owner_[i] = owner_[v];
    m.input_.col(i) = input_.col(v);
  }
  return m;
}

SurfaceModel SurfaceModel::with_released(const std::vector<int>& released) const {
  SurfaceModel m;
  m.trees_ = trees_;
  m.feature_edges_ = feature_edges_;
  m.diagonal_ = diagonal_;
  m.kinds_ = kinds_;
  m.owner_ = owner_;
  m.input_ = input_;
  for (int node : released)
    if (node >= 0 && node < static_cast<int>(kinds_.size()) && kinds_[node] != NodeKind::kInterior) {
      m.kinds_[node] = NodeKind::kReleased;
      m.owner_[node] = -1;
    }
  return m;
}

int SurfaceModel::num_patches() const { return static_cast<int>(trees_->patches.size()); }
int SurfaceModel::num_curves() const { return static_cast<int>(trees_->curves.size()); }
int SurfaceModel::count(NodeKind k) const { return static_cast<int>(std::count(kinds_.begin(), kinds_.end(), k)); }

Eigen::Vector3d SurfaceModel::project(int node, const Eigen::Vector3d& p) const {
  switch (kinds_[node]) {
    case NodeKind::kInterior:
    case NodeKind::kReleased: return p;
    case NodeKind::kCorner: return input_.col(node);
    case NodeKind::kSurface: return to_vector(trees_->patches[owner_[node]]->tree.closest_point(to_point(p)));
    case NodeKind::kFeature: return to_vector(trees_->curves[owner_[node]]->tree.closest_point(to_point(p)));
  }
  return p;
}

Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 2> SurfaceModel::tangents(int node, const Eigen::Vector3d& p) const {
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 2> t;
  if (kinds_[node] == NodeKind::kSurface) {
    const auto hit = trees_->patches[owner_[node]]->tree.closest_point_and_primitive(to_point(p));
    const auto& tri = *hit.second;
    const Eigen::Vector3d a = to_vector(tri[0]), b = to_vector(tri[1]), c = to_vector(tri[2]);
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const Eigen::Vector3d t1 = (b - a).normalized();
    t.resize(3, 2);
    t.col(0) = t1;
    t.col(1) = n.cross(t1);
  } else if (kinds_[node] == NodeKind::kFeature) {
    const auto hit = trees_->curves[owner_[node]]->tree.closest_point_and_primitive(to_point(p));
    t.resize(3, 1);
    t.col(0) = (to_vector(hit.second->target()) - to_vector(hit.second->source())).normalized();
  } else {
    t.resize(3, 0);
  }
  return t;
}

Eigen::Vector3d SurfaceModel::project_with_direction(int node, const Eigen::Vector3d& p, Eigen::Vector3d& direction) const {
  direction.setZero();
  if (kinds_[node] == NodeKind::kSurface) {
    const auto hit = trees_->patches[owner_[node]]->tree.closest_point_and_primitive(to_point(p));
    const auto& tri = *hit.second;
    const Eigen::Vector3d a = to_vector(tri[0]), b = to_vector(tri[1]), c = to_vector(tri[2]);
    direction = (b - a).cross(c - a).normalized();
    return to_vector(hit.first);
  }
  if (kinds_[node] == NodeKind::kFeature) {
    const auto hit = trees_->curves[owner_[node]]->tree.closest_point_and_primitive(to_point(p));
    direction = (to_vector(hit.second->target()) - to_vector(hit.second->source())).normalized();
    return to_vector(hit.first);
  }
  return project(node, p);
}

double SurfaceModel::distance_to_surface(const Eigen::Vector3d& p) const {
  return std::sqrt(trees_->whole.squared_distance(to_point(p)));
}

double SurfaceModel::distance_to_quads(const Eigen::Vector3d& p) const {
  return std::sqrt(trees_->as_measured.squared_distance(to_point(p)));
}

}  // namespace hexshape::boundary
