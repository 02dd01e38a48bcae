// Runs under mpirun -np N (ctest label mpi): every rank builds the same seeded mesh, takes its
// METIS piece, and checks (1) the halo set up from the piece alone equals the one computed from
// all pieces, (2) an exchange brings every held-but-not-owned node its owner's position, (3)
// per-node sums over cells gathered on owned nodes plus a global reduction equal the serial
// figures: what a distributed objective and gradient rest on. Exit 0 only when every rank passes.
#include "mesh/generators.hpp"
#include "parallel/communicator.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

using namespace hexshape;

namespace {

int failures = 0;
void check(bool ok, const std::string& what, int rank) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "rank %d: FAILED %s\n", rank, what.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  {
    const parallel::Communicator comm;
    mesh::HexMesh box = mesh::structured_box(10, 9, 8);
    mesh::SplitMix64 rng(42);
    for (int v = 0; v < box.num_points(); ++v)
      for (int d = 0; d < 3; ++d) box.points(d, v) += 0.02 * rng.uniform(-1.0, 1.0);

    const parallel::Partition partition = parallel::partition_cells(box, comm.size());
    std::vector<parallel::Piece<8>> pieces;
    for (int p = 0; p < comm.size(); ++p) pieces.push_back(parallel::make_piece(box, partition, p));
    const parallel::Piece<8>& piece = pieces[comm.rank()];
    const parallel::HaloExchange exchange(comm, piece);
    const parallel::Halo expected = parallel::make_halos(pieces)[comm.rank()];
    check(exchange.halo().neighbours == expected.neighbours, "neighbours", comm.rank());
    check(exchange.halo().send == expected.send, "send lists", comm.rank());
    check(exchange.halo().receive == expected.receive, "receive lists", comm.rank());

    Eigen::Matrix3Xd points = piece.mesh.points;
    for (std::size_t i = 0; i < piece.global_node.size(); ++i)
      if (piece.node_owner[i] != comm.rank()) points.col(static_cast<Eigen::Index>(i)).setConstant(std::nan(""));
    exchange.update(points);
    check(points == piece.mesh.points, "positions after the exchange", comm.rank());

    // Per-node sums of a cell quantity (the cell's centroid x times its id), as a gradient is
    // gathered, and the global sum over owned nodes.
    std::vector<double> local(piece.global_node.size(), 0.0);
    for (std::size_t c = 0; c < piece.mesh.cells.size(); ++c) {
      double x = 0;
      for (int v : piece.mesh.cells[c]) x += points(0, v) / 8.0;
      for (int v : piece.mesh.cells[c]) local[v] += x * (piece.global_cell[c] + 1);
    }
    std::vector<double> serial(box.num_points(), 0.0);
    for (int c = 0; c < box.num_cells(); ++c) {
      double x = 0;
      for (int v : box.cells[c]) x += box.points(0, v) / 8.0;
      for (int v : box.cells[c]) serial[v] += x * (c + 1);
    }
    double mine = 0, total = 0;
    for (std::size_t i = 0; i < local.size(); ++i)
      if (piece.node_owner[i] == comm.rank()) {
        check(std::abs(local[i] - serial[piece.global_node[i]]) <= 1e-12 * std::abs(serial[piece.global_node[i]]),
              "node sum at node " + std::to_string(piece.global_node[i]), comm.rank());
        mine += local[i];
      }
    for (double s : serial) total += s;
    const double reduced = comm.sum(mine);
    check(std::abs(reduced - total) <= 1e-12 * std::abs(total), "global sum", comm.rank());
    check(comm.sum(1L) == comm.size(), "count of ranks", comm.rank());
    check(comm.max(static_cast<double>(comm.rank())) == comm.size() - 1.0, "max", comm.rank());
    check(comm.any(comm.rank() == comm.size() - 1), "any", comm.rank());

    const long all_failures = comm.sum(static_cast<long>(failures));
    const long halo_bytes = comm.sum(exchange.bytes_sent());
    if (comm.rank() == 0)
      std::printf("%d ranks, %d cut faces, %ld halo bytes per exchange in all: %ld failed checks\n", comm.size(),
                  partition.cut_faces, halo_bytes, all_failures);
    failures = static_cast<int>(all_failures);
  }
  MPI_Finalize();
  return failures == 0 ? 0 : 1;
}
