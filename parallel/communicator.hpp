#pragma once
// The MPI side of a distributed run: global reductions (every rank gets the same value, so every
// rank takes the same decisions: objective, dot products, line-search tests, worst quality) and
// the halo exchange that brings each piece the positions of the nodes it holds but others own.
// One exchange per evaluation; buffers are sized once, so an exchange allocates nothing.
#include "parallel/partition.hpp"

#include <Eigen/Core>
#include <mpi.h>

#include <cstdint>
#include <vector>

namespace hexshape::parallel {

class Communicator {
 public:
  explicit Communicator(MPI_Comm comm = MPI_COMM_WORLD);
  int rank() const { return rank_; }
  int size() const { return size_; }
  MPI_Comm comm() const { return comm_; }

  double sum(double v) const;
  long sum(long v) const;
  double max(double v) const;
  double min(double v) const;
  bool any(bool v) const;
  // Element-wise sum / max in place.
  void sum(double* values, int count) const;
  void max(double* values, int count) const;
  // Element-wise integer sum in place (exact: optimizers/exact_sum.hpp's words).
  void sum(std::int64_t* values, int count) const;
  // Reductions performed so far (a measure of the synchronisation cost of an iteration).
  long reductions() const { return reductions_; }

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  mutable long reductions_ = 0;
};

class HaloExchange {
 public:
  // Builds the send and receive lists from the piece alone: each rank asks every owner for the
  // global ids it needs (one all-to-all at set-up), so no rank needs the whole mesh.
  template <int K>
  HaloExchange(const Communicator& comm, const Piece<K>& piece);

  // Overwrites the columns of the nodes this piece does not own with their owners' values.
  void update(Eigen::Matrix3Xd& values) const;
  const Halo& halo() const { return halo_; }
  // Bytes this rank sends per exchange.
  long bytes_sent() const { return 3 * static_cast<long>(sizeof(double)) * halo_.send_count(); }

 private:
  const Communicator& comm_;
  Halo halo_;
  mutable std::vector<std::vector<double>> send_buffer_, receive_buffer_;
  mutable std::vector<MPI_Request> requests_;
};

}  // namespace hexshape::parallel
