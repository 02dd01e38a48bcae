// Under mpirun -np N, on a mesh partitioned by `hexshape partition IN DIR --parts N`: each rank
// reads only its own piece (read_partitioned_piece), sets up the HaloExchange from it, checks that
// one exchange brings every held-but-not-owned node its owner's position, then times R exchanges
// and R one-value all-reduces (what a distributed evaluation and a minimizer's dot product cost).
// Rank 0 prints one JSON object: per rank the cells, ghosts, nodes, neighbours and bytes sent per
// exchange, and the wall time per exchange and per reduction (the slowest rank's mean; on an
// oversubscribed machine these are scheduling-bound, the byte counts are exact).
//   mpirun -np N build/bin/bench_halo_mpi DIR/STEM.pvtu [REPETITIONS]
#include "mesh/error.hpp"
#include "mesh/pvtu.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partitioned_io.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace hexshape;

namespace {

std::string list(const std::vector<long>& values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + std::to_string(values[i]);
  return s + "]";
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int status = 0;
  {
    const parallel::Communicator comm;
    if (argc < 2) {
      if (comm.rank() == 0) std::fprintf(stderr, "usage: mpirun -np N bench_halo_mpi INDEX.pvtu [REPETITIONS]\n");
      MPI_Finalize();
      return 2;
    }
    const int repetitions = argc > 2 ? std::atoi(argv[2]) : 200;
    parallel::Piece<8> piece;
    try {
      const int pieces = static_cast<int>(mesh::read_pvtu_index(argv[1]).pieces.size());
      if (pieces != comm.size())
        throw InputError(std::string(argv[1]) + ": " + std::to_string(pieces) + " pieces for " + std::to_string(comm.size()) +
                         " ranks");
      piece = parallel::read_partitioned_piece<8>(argv[1], comm.rank());
    } catch (const InputError& e) {
      std::fprintf(stderr, "bench_halo_mpi: rank %d: error: %s\n", comm.rank(), e.what());
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
    const parallel::HaloExchange exchange(comm, piece);

    Eigen::Matrix3Xd points = piece.mesh.points;
    for (std::size_t i = 0; i < piece.global_node.size(); ++i)
      if (piece.node_owner[i] != comm.rank()) points.col(static_cast<Eigen::Index>(i)).setConstant(std::nan(""));
    exchange.update(points);
    const long wrong = comm.sum(static_cast<long>(points == piece.mesh.points ? 0 : 1));

    MPI_Barrier(MPI_COMM_WORLD);
    double t = MPI_Wtime();
    for (int r = 0; r < repetitions; ++r) exchange.update(points);
    const double exchange_s = comm.max((MPI_Wtime() - t) / repetitions);
    MPI_Barrier(MPI_COMM_WORLD);
    t = MPI_Wtime();
    double x = 1.0;
    for (int r = 0; r < repetitions; ++r) x = comm.sum(x) / comm.size();
    const double reduce_s = comm.max((MPI_Wtime() - t) / repetitions);

    const long mine[5] = {piece.own_cells, static_cast<long>(piece.mesh.num_cells() - piece.own_cells),
                          static_cast<long>(piece.global_node.size()), static_cast<long>(exchange.halo().neighbours.size()),
                          exchange.bytes_sent()};
    std::vector<long> all(5 * static_cast<std::size_t>(comm.size()));
    MPI_Gather(mine, 5, MPI_LONG, all.data(), 5, MPI_LONG, 0, MPI_COMM_WORLD);
    if (comm.rank() == 0) {
      std::vector<long> column[5];
      for (int p = 0; p < comm.size(); ++p)
        for (int k = 0; k < 5; ++k) column[k].push_back(all[5 * static_cast<std::size_t>(p) + k]);
      std::printf(
          "{\"ranks\": %d, \"repetitions\": %d, \"exchange_checked\": %s, \"own_cells\": %s, \"ghost_cells\": %s, "
          "\"nodes\": %s, \"neighbours\": %s, \"bytes_sent_per_exchange\": %s, \"seconds_per_exchange\": %.9g, "
          "\"seconds_per_allreduce\": %.9g, \"allreduce_value\": %.17g}\n",
          comm.size(), repetitions, wrong == 0 ? "true" : "false", list(column[0]).c_str(), list(column[1]).c_str(),
          list(column[2]).c_str(), list(column[3]).c_str(), list(column[4]).c_str(), exchange_s, reduce_s, x);
    }
    status = wrong == 0 ? 0 : 1;
  }
  MPI_Finalize();
  return status;
}
