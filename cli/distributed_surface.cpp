#include "cli/distributed_surface.hpp"

#ifdef HEXSHAPE_WITH_MPI
#include "mesh/element_geometry.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>

namespace hexshape::cli {
namespace {

// Every rank's `mine` on every rank, in rank order.
template <class T>
std::vector<T> gather_all(const parallel::Communicator& comm, const std::vector<T>& mine, MPI_Datatype type) {
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(comm.size()), offsets(comm.size() + 1, 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.comm());
  for (int r = 0; r < comm.size(); ++r) offsets[r + 1] = offsets[r] + counts[r];
  std::vector<T> all(offsets.back());
  MPI_Allgatherv(mine.data(), count, type, all.data(), counts.data(), offsets.data(), type, comm.comm());
  return all;
}

}  // namespace

boundary::BoundaryQuads gather_boundary(const parallel::Communicator& comm, const parallel::Piece<8>& piece, bool with_defects,
                                        std::vector<int>& global_ids) {
  const mesh::HexMesh& m = piece.mesh;
  // A face of an own cell is on the boundary when no other cell of the piece has its nodes: every
  // cell sharing a face with an own cell is in the piece (the ghost layer).
  struct Face {
    std::array<int, 4> sorted;
    int cell, local;
  };
  std::vector<Face> faces;
  faces.reserve(6 * static_cast<std::size_t>(m.num_cells()));
  for (int c = 0; c < m.num_cells(); ++c)
    for (int f = 0; f < 6; ++f) {
      Face face{{}, c, f};
      for (int q = 0; q < 4; ++q) face.sorted[q] = m.cells[c][mesh::kHexFaces[f][q]];
      std::sort(face.sorted.begin(), face.sorted.end());
      faces.push_back(face);
    }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.sorted < b.sorted; });
  // Per boundary face of an own cell: the single process's order (its smallest global node, the
  // global cell, the face in the cell; mesh::build_topology), its nodes' global ids, their points.
  std::vector<int> ints;
  std::vector<double> coordinates;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t run = i + 1;
    while (run < faces.size() && faces[run].sorted == faces[i].sorted) ++run;
    if (run == i + 1 && faces[i].cell < piece.own_cells) {
      const Face& f = faces[i];
      ints.push_back(piece.global_node[f.sorted[0]]);  // global_node increases with the local id
      ints.push_back(piece.global_cell[f.cell]);
      ints.push_back(f.local);
      for (int q = 0; q < 4; ++q) {
        const int v = m.cells[f.cell][mesh::kHexFaces[f.local][q]];
        ints.push_back(piece.global_node[v]);
        for (int k = 0; k < 3; ++k) coordinates.push_back(m.points(k, v));
      }
    }
    i = run;
  }
  std::vector<Face>().swap(faces);
  const std::vector<int> all_ints = gather_all(comm, ints, MPI_INT);
  const std::vector<double> all_coordinates = gather_all(comm, coordinates, MPI_DOUBLE);
  const std::size_t n = all_ints.size() / 7;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::lexicographical_compare(&all_ints[7 * a], &all_ints[7 * a + 3], &all_ints[7 * b], &all_ints[7 * b + 3]);
  });
  global_ids.clear();
  for (std::size_t i = 0; i < n; ++i) global_ids.insert(global_ids.end(), &all_ints[7 * i + 3], &all_ints[7 * i + 7]);
  std::sort(global_ids.begin(), global_ids.end());
  global_ids.erase(std::unique(global_ids.begin(), global_ids.end()), global_ids.end());
  const auto index = [&](int global) {
    const auto at = std::lower_bound(global_ids.begin(), global_ids.end(), global);
    return at != global_ids.end() && *at == global ? static_cast<int>(at - global_ids.begin()) : -1;
  };
  boundary::BoundaryQuads b;
  b.points.resize(3, static_cast<Eigen::Index>(global_ids.size()));
  b.quads.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = order[i];
    for (int q = 0; q < 4; ++q) {
      const int v = index(all_ints[7 * r + 3 + q]);
      b.quads[i][q] = v;
      for (int k = 0; k < 3; ++k) b.points(k, v) = all_coordinates[12 * r + 3 * q + k];
    }
  }
  b.node_ids = global_ids;
  if (!with_defects) return b;

  // The edges of tangled own cells, both ends on the boundary (the others cannot be features).
  std::vector<int> edges;
  for (int c = 0; c < piece.own_cells; ++c) {
    if (!mesh::cell_tangled(mesh::cell_points(m, c))) continue;
    for (const auto& e : mesh::kHexEdges) {
      const int a = index(piece.global_node[m.cells[c][e[0]]]), z = index(piece.global_node[m.cells[c][e[1]]]);
      if (a < 0 || z < 0) continue;
      edges.push_back(std::min(a, z));
      edges.push_back(std::max(a, z));
    }
  }
  const std::vector<int> all_edges = gather_all(comm, edges, MPI_INT);
  for (std::size_t i = 0; i + 1 < all_edges.size(); i += 2) b.tangled_edges.emplace_back(all_edges[i], all_edges[i + 1]);
  // The bounding box of the pieces' nodes (every used node of the mesh).
  double box[6];
  std::fill(std::begin(box), std::end(box), -std::numeric_limits<double>::infinity());
  for (int v = 0; v < m.num_points(); ++v)
    for (int k = 0; k < 3; ++k) {
      box[k] = std::max(box[k], -m.points(k, v));
      box[3 + k] = std::max(box[3 + k], m.points(k, v));
    }
  comm.max(box, 6);
  const Eigen::Vector3d lo(-box[0], -box[1], -box[2]), hi(box[3], box[4], box[5]);
  b.diagonal = std::max((hi - lo).norm(), 1e-300);
  return b;
}

double whole_mesh_diagonal(const mesh::HexMesh& mesh) {
  const Eigen::Vector3d lo = mesh.points.rowwise().minCoeff(), hi = mesh.points.rowwise().maxCoeff();
  return std::max((hi - lo).norm(), 1e-300);
}

std::shared_ptr<const boundary::SurfaceModel> piece_surface(const parallel::Communicator& comm, const parallel::Piece<8>& piece,
                                                            double feature_angle, std::optional<double> diagonal) {
  std::vector<int> global_ids;
  boundary::BoundaryQuads quads = gather_boundary(comm, piece, true, global_ids);
  if (diagonal) quads.diagonal = *diagonal;
  const boundary::SurfaceModel whole(std::move(quads), boundary::SurfaceModelOptions{feature_angle, {}});
  std::vector<int> nodes(piece.global_node.size(), -1);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto at = std::lower_bound(global_ids.begin(), global_ids.end(), piece.global_node[i]);
    if (at != global_ids.end() && *at == piece.global_node[i]) nodes[i] = static_cast<int>(at - global_ids.begin());
  }
  return std::make_shared<const boundary::SurfaceModel>(whole.renumbered(nodes));
}

}  // namespace hexshape::cli
#endif
