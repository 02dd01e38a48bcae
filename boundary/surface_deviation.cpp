#include "boundary/surface_deviation.hpp"

#include "mesh/error.hpp"
#include "mesh/topology.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace hexshape::boundary {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<Kernel::Triangle_3>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>>>;

struct Boundary {
  Triangles triangles;
  std::vector<int> nodes;  // boundary nodes, increasing
};

Boundary boundary_of(const mesh::HexMesh& mesh, const char* which) {
  const mesh::HexTopology topology = mesh::build_topology(mesh);
  if (topology.boundary_faces.empty()) throw InputError(std::string("surface deviation: the ") + which + " mesh has no boundary");
  Boundary b;
  auto at = [&](int v) { return Kernel::Point_3(mesh.points(0, v), mesh.points(1, v), mesh.points(2, v)); };
  for (const auto& q : topology.boundary_faces) {
    b.triangles.emplace_back(at(q[0]), at(q[1]), at(q[2]));
    b.triangles.emplace_back(at(q[0]), at(q[2]), at(q[3]));
  }
  for (int v = 0; v < mesh.num_points(); ++v)
    if (topology.boundary_node[v]) b.nodes.push_back(v);
  return b;
}

// Distances from the given nodes of `from` to the triangles of `to` (parallel over nodes).
std::vector<double> distances(const mesh::HexMesh& from, const std::vector<int>& nodes, const Triangles& to) {
  Tree tree(to.cbegin(), to.cend());
  tree.accelerate_distance_queries();
  std::vector<double> d(nodes.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(nodes.size()); ++i) {
    const auto p = from.points.col(nodes[i]);
    d[i] = std::sqrt(tree.squared_distance(Kernel::Point_3(p.x(), p.y(), p.z())));
  }
  return d;
}

}  // namespace

SurfaceDeviation surface_deviation(const mesh::HexMesh& reference, const mesh::HexMesh& other) {
  const Boundary ref = boundary_of(reference, "reference"), oth = boundary_of(other, "other");
  const std::vector<double> forward = distances(other, oth.nodes, ref.triangles);
  const std::vector<double> backward = distances(reference, ref.nodes, oth.triangles);

  SurfaceDeviation s;
  const Eigen::Vector3d lo = reference.points.rowwise().minCoeff(), hi = reference.points.rowwise().maxCoeff();
  s.diagonal = std::max((hi - lo).norm(), 1e-300);
  s.node_distance.assign(other.num_points(), 0.0);
  double sum = 0;
  for (std::size_t i = 0; i < forward.size(); ++i) {
    s.node_distance[oth.nodes[i]] = forward[i];
    s.max_forward = std::max(s.max_forward, forward[i]);
    sum += forward[i];
  }
  for (double d : backward) {
    s.max_backward = std::max(s.max_backward, d);
    sum += d;
  }
  s.max_forward /= s.diagonal;
  s.max_backward /= s.diagonal;
  s.max = std::max(s.max_forward, s.max_backward);
  s.mean = sum / static_cast<double>(forward.size() + backward.size()) / s.diagonal;
  return s;
}

double quad_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                     const Eigen::Vector3d& q3) {
  const auto at = [](const Eigen::Vector3d& x) { return Kernel::Point_3(x.x(), x.y(), x.z()); };
  const Kernel::Point_3 a = at(p), b0 = at(q0), b1 = at(q1), b2 = at(q2), b3 = at(q3);
  // As the AABB tree measures (its closest point, then the squared distance to it), so that the
  // bits are the tree's.
  const auto project = Kernel().construct_projected_point_3_object();
  const auto squared = Kernel().compute_squared_distance_3_object();
  return std::sqrt(std::min(squared(a, project(Kernel::Triangle_3(b0, b1, b2), a)), squared(a, project(Kernel::Triangle_3(b0, b2, b3), a))));
}

std::vector<int> nearest_quads(const Eigen::Matrix3Xd& points, const std::vector<std::array<int, 4>>& quads,
                               const Eigen::Matrix3Xd& queries, int threads, const std::vector<int>* hints) {
  std::vector<int> nearest(queries.cols(), -1);
  if (quads.empty()) return nearest;
  auto at = [&](int v) { return Kernel::Point_3(points(0, v), points(1, v), points(2, v)); };
  Triangles triangles;
  triangles.reserve(2 * quads.size());
  for (const auto& q : quads) {
    triangles.emplace_back(at(q[0]), at(q[1]), at(q[2]));
    triangles.emplace_back(at(q[0]), at(q[2]), at(q[3]));
  }
  Tree tree(triangles.cbegin(), triangles.cend());
  tree.build();
  if (!hints) tree.accelerate_distance_queries();
#pragma omp parallel for schedule(static) num_threads(threads > 0 ? threads : omp_get_max_threads())
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(queries.cols()); ++i) {
    const Kernel::Point_3 p(queries(0, i), queries(1, i), queries(2, i));
    std::pair<Kernel::Point_3, Triangles::const_iterator> hit;
    if (hints) {
      const auto start = triangles.cbegin() + 2 * (*hints)[i];
      hit = tree.closest_point_and_primitive(p, {start->vertex(0), start});
    } else {
      hit = tree.closest_point_and_primitive(p);
    }
    nearest[i] = static_cast<int>((hit.second - triangles.cbegin()) / 2);
  }
  return nearest;
}

}  // namespace hexshape::boundary
