#include "parallel/communicator.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace hexshape::parallel {

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

namespace {
template <class T>
T all_reduce(T v, MPI_Datatype type, MPI_Op op, MPI_Comm comm) {
  T out{};
  MPI_Allreduce(&v, &out, 1, type, op, comm);
  return out;
}
}  // namespace

double Communicator::sum(double v) const { return ++reductions_, all_reduce(v, MPI_DOUBLE, MPI_SUM, comm_); }
long Communicator::sum(long v) const { return ++reductions_, all_reduce(v, MPI_LONG, MPI_SUM, comm_); }
double Communicator::max(double v) const { return ++reductions_, all_reduce(v, MPI_DOUBLE, MPI_MAX, comm_); }
double Communicator::min(double v) const { return ++reductions_, all_reduce(v, MPI_DOUBLE, MPI_MIN, comm_); }
bool Communicator::any(bool v) const { return ++reductions_, all_reduce(v ? 1 : 0, MPI_INT, MPI_LOR, comm_) != 0; }

void Communicator::sum(double* values, int count) const {
  ++reductions_;
  MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_DOUBLE, MPI_SUM, comm_);
}

void Communicator::sum(std::int64_t* values, int count) const {
  ++reductions_;
  MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_INT64_T, MPI_SUM, comm_);
}

void Communicator::max(double* values, int count) const {
  ++reductions_;
  MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_DOUBLE, MPI_MAX, comm_);
}

template <int K>
HaloExchange::HaloExchange(const Communicator& comm, const Piece<K>& piece) : comm_(comm) {
  const int p = comm.size();
  // What this rank needs from each owner: global ids, increasing (global_node is increasing).
  std::vector<std::vector<int>> need(p);
  std::vector<std::vector<int>> need_local(p);
  for (std::size_t i = 0; i < piece.global_node.size(); ++i) {
    const int owner = piece.node_owner[i];
    if (owner == comm.rank()) continue;
    if (owner < 0 || owner >= p) throw std::invalid_argument("halo: node owner outside the communicator");
    need[owner].push_back(piece.global_node[i]);
    need_local[owner].push_back(static_cast<int>(i));
  }
  std::vector<int> send_counts(p), receive_counts(p);
  for (int q = 0; q < p; ++q) send_counts[q] = static_cast<int>(need[q].size());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm.comm());
  std::vector<int> send_offsets(p + 1, 0), receive_offsets(p + 1, 0);
  for (int q = 0; q < p; ++q) {
    send_offsets[q + 1] = send_offsets[q] + send_counts[q];
    receive_offsets[q + 1] = receive_offsets[q] + receive_counts[q];
  }
  std::vector<int> asked(send_offsets[p]), asked_of_me(receive_offsets[p]);
  for (int q = 0; q < p; ++q) std::copy(need[q].begin(), need[q].end(), asked.begin() + send_offsets[q]);
  MPI_Alltoallv(asked.data(), send_counts.data(), send_offsets.data(), MPI_INT, asked_of_me.data(), receive_counts.data(),
                receive_offsets.data(), MPI_INT, comm.comm());

  for (int q = 0; q < p; ++q) {
    if (need[q].empty() && receive_counts[q] == 0) continue;
    halo_.neighbours.push_back(q);
    halo_.receive.push_back(need_local[q]);
    std::vector<int> send;
    for (int k = receive_offsets[q]; k < receive_offsets[q + 1]; ++k) {
      const auto it = std::lower_bound(piece.global_node.begin(), piece.global_node.end(), asked_of_me[k]);
      if (it == piece.global_node.end() || *it != asked_of_me[k] || piece.node_owner[it - piece.global_node.begin()] != comm.rank())
        throw std::invalid_argument("halo: rank " + std::to_string(q) + " asks for a node this rank does not own");
      send.push_back(static_cast<int>(it - piece.global_node.begin()));
    }
    halo_.send.push_back(std::move(send));
  }
  for (std::size_t n = 0; n < halo_.neighbours.size(); ++n) {
    send_buffer_.emplace_back(3 * halo_.send[n].size());
    receive_buffer_.emplace_back(3 * halo_.receive[n].size());
  }
  requests_.resize(2 * halo_.neighbours.size());
}

void HaloExchange::update(Eigen::Matrix3Xd& values) const {
  const int n = static_cast<int>(halo_.neighbours.size());
  constexpr int kTag = 17;
  for (int i = 0; i < n; ++i) {
    MPI_Irecv(receive_buffer_[i].data(), static_cast<int>(receive_buffer_[i].size()), MPI_DOUBLE, halo_.neighbours[i], kTag,
              comm_.comm(), &requests_[i]);
  }
  for (int i = 0; i < n; ++i) {
    double* out = send_buffer_[i].data();
    for (int v : halo_.send[i])
      for (int d = 0; d < 3; ++d) *out++ = values(d, v);
    MPI_Isend(send_buffer_[i].data(), static_cast<int>(send_buffer_[i].size()), MPI_DOUBLE, halo_.neighbours[i], kTag,
              comm_.comm(), &requests_[n + i]);
  }
  MPI_Waitall(2 * n, requests_.data(), MPI_STATUSES_IGNORE);
  for (int i = 0; i < n; ++i) {
    const double* in = receive_buffer_[i].data();
    for (int v : halo_.receive[i])
      for (int d = 0; d < 3; ++d) values(d, v) = *in++;
  }
}

template HaloExchange::HaloExchange(const Communicator&, const Piece<8>&);
template HaloExchange::HaloExchange(const Communicator&, const Piece<4>&);

}  // namespace hexshape::parallel
