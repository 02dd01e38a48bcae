#include "mesh/generators.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "mesh/topology.hpp"

#include <limits>
#include <string>

namespace hexshape::mesh {

HexMesh structured_box(int nx, int ny, int nz, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  if (nx < 1 || ny < 1 || nz < 1) throw InputError("structured box: cell counts must be positive");
  if (!((hi - lo).array() > 0.0).all()) throw InputError("structured box: extents must be positive");
  const long long points = static_cast<long long>(nx + 1) * (ny + 1) * (nz + 1);
  if (points > std::numeric_limits<int>::max()) throw InputError("structured box: too many nodes");
  HexMesh mesh;
  mesh.points.resize(3, points);
  auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        mesh.points.col(id(i, j, k)) =
            lo + (hi - lo).cwiseProduct(Eigen::Vector3d(double(i) / nx, double(j) / ny, double(k) / nz));
  mesh.cells.reserve(static_cast<std::size_t>(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        mesh.cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                              id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                              id(i, j + 1, k + 1)});
  return mesh;
}

QuadMesh structured_rectangle(int nx, int ny, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  if (nx < 1 || ny < 1) throw InputError("structured rectangle: cell counts must be positive");
  if (!((hi - lo).array() > 0.0).all()) throw InputError("structured rectangle: extents must be positive");
  QuadMesh mesh;
  mesh.points.resize(3, static_cast<Eigen::Index>(nx + 1) * (ny + 1));
  auto id = [&](int i, int j) { return i + (nx + 1) * j; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      mesh.points.col(id(i, j)) << lo.x() + (hi.x() - lo.x()) * i / nx, lo.y() + (hi.y() - lo.y()) * j / ny, 0.0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) mesh.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return mesh;
}

template <int K>
PerturbReport perturb_free_nodes(CellMesh<K>& mesh, const PerturbOptions& options) {
  if (!(options.amplitude >= 0.0)) throw InputError("perturbation amplitude must be >= 0");
  const Topology<K> topology = build_topology(mesh);
  const FreeNodes free = free_nodes(mesh, topology);
  // The shortest incident edge of each node, measured before anything moves.
  std::vector<double> h(mesh.num_points(), std::numeric_limits<double>::infinity());
  for (int v = 0; v < mesh.num_points(); ++v)
    for (int e = topology.edge_offsets[v]; e < topology.edge_offsets[v + 1]; ++e)
      h[v] = std::min(h[v], (mesh.points.col(topology.edge_neighbors[e]) - mesh.points.col(v)).norm());
  // For quads, the plane the offsets stay in: the mean of the cell normals.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  if constexpr (K == 4)
    for (int c = 0; c < mesh.num_cells(); ++c) normal += quad_normal(cell_points(mesh, c));
  if (normal.norm() > 0) normal.normalize();

  SplitMix64 rng(options.seed);
  PerturbReport report;
  for (int v : free.nodes) {
    const Eigen::Vector3d original = mesh.points.col(v);
    bool placed = false;
    for (int attempt = 0; attempt <= options.max_redraws && !placed; ++attempt) {
      Eigen::Vector3d offset;
      for (int d = 0; d < 3; ++d) offset[d] = rng.uniform(-1.0, 1.0) * options.amplitude * h[v];
      if (K == 4 && options.planar) offset -= offset.dot(normal) * normal;
      mesh.points.col(v) = original + offset;
      placed = true;
      for (int i = topology.node_offsets[v]; i < topology.node_offsets[v + 1] && placed; ++i)
        placed = !cell_tangled(cell_points(mesh, topology.node_cells[i]));
      if (!placed) ++report.redraws;
    }
    if (placed) {
      ++report.moved;
    } else {
      mesh.points.col(v) = original;
      ++report.left_alone;
    }
  }
  return report;
}

template PerturbReport perturb_free_nodes(CellMesh<8>&, const PerturbOptions&);
template PerturbReport perturb_free_nodes(CellMesh<4>&, const PerturbOptions&);

}  // namespace hexshape::mesh
