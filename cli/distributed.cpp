#include "cli/distributed.hpp"

#include <cstdlib>

#ifdef HEXSHAPE_WITH_MPI
#include "cli/arguments.hpp"
#include "cli/interrupt.hpp"
#include "cli/mesh_input.hpp"
#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"

#include <mpi.h>
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <exception>
#include <functional>
#include <iostream>
#include <memory>
#endif

namespace hexshape::cli {

#ifndef HEXSHAPE_WITH_MPI

bool launched_by_mpirun() { return false; }
MpiSession::MpiSession(int*, char***) {}
MpiSession::~MpiSession() = default;
int mpi_size() { return 1; }
int mpi_rank() { return 0; }
std::optional<int> optimize_distributed(const DistributedJob&) { return std::nullopt; }

#else

namespace {

bool g_mpi_started = false;

// The transport of a distributed Problem: MPI reductions and the halo exchange of one piece,
// counted for the report. HEXSHAPE_TEST_KILL="RANK:EXCHANGE" (tests only) makes rank RANK kill
// itself with SIGKILL at its EXCHANGE-th exchange, as a crashed node would.
class MpiProcessGroup final : public optimizers::ProcessGroup {
 public:
  template <int K>
  MpiProcessGroup(const parallel::Communicator& comm, const parallel::Piece<K>& piece) : comm_(comm), halo_(comm, piece) {
    if (const char* kill = std::getenv("HEXSHAPE_TEST_KILL")) {
      int rank = -1;
      long at = 0;
      if (std::sscanf(kill, "%d:%ld", &rank, &at) == 2 && rank == comm.rank()) kill_at_ = at;
    }
  }
  int rank() const override { return comm_.rank(); }
  int size() const override { return comm_.size(); }
  void sum(double* values, int count) const override { comm_.sum(values, count); }
  void max(double* values, int count) const override { comm_.max(values, count); }
  void exchange(Eigen::Matrix3Xd& points) const override {
    if (++exchanges_ == kill_at_) std::raise(SIGKILL);
    halo_.update(points);
  }
  long exchanges() const { return exchanges_; }
  long bytes_per_exchange() const { return halo_.bytes_sent(); }

 private:
  const parallel::Communicator& comm_;
  parallel::HaloExchange halo_;
  mutable long exchanges_ = 0;
  long kill_at_ = -1;
};

constexpr int kTagPiece = 31, kTagPositions = 32;

template <int K>
void send_piece(const parallel::Piece<K>& p, int to, MPI_Comm comm) {
  const int nodes = static_cast<int>(p.global_node.size()), cells = p.mesh.num_cells();
  std::vector<int> ints = {p.part, p.own_cells, nodes, cells, p.mesh.has_fixed() ? 1 : 0};
  ints.reserve(ints.size() + 2 * nodes + cells * (K + 1) + (p.mesh.has_fixed() ? nodes : 0));
  ints.insert(ints.end(), p.global_node.begin(), p.global_node.end());
  ints.insert(ints.end(), p.node_owner.begin(), p.node_owner.end());
  ints.insert(ints.end(), p.global_cell.begin(), p.global_cell.end());
  for (const auto& c : p.mesh.cells) ints.insert(ints.end(), c.begin(), c.end());
  if (p.mesh.has_fixed()) ints.insert(ints.end(), p.mesh.fixed.begin(), p.mesh.fixed.end());
  const long count = static_cast<long>(ints.size());
  MPI_Send(&count, 1, MPI_LONG, to, kTagPiece, comm);
  MPI_Send(ints.data(), static_cast<int>(count), MPI_INT, to, kTagPiece, comm);
  MPI_Send(p.mesh.points.data(), 3 * nodes, MPI_DOUBLE, to, kTagPiece, comm);
}

template <int K>
parallel::Piece<K> receive_piece(MPI_Comm comm) {
  long count = 0;
  MPI_Recv(&count, 1, MPI_LONG, 0, kTagPiece, comm, MPI_STATUS_IGNORE);
  std::vector<int> ints(count);
  MPI_Recv(ints.data(), static_cast<int>(count), MPI_INT, 0, kTagPiece, comm, MPI_STATUS_IGNORE);
  parallel::Piece<K> p;
  p.part = ints[0];
  p.own_cells = ints[1];
  const int nodes = ints[2], cells = ints[3];
  const bool fixed = ints[4] != 0;
  auto at = ints.begin() + 5;
  auto take = [&](std::vector<int>& out, int n) {
    out.assign(at, at + n);
    at += n;
  };
  take(p.global_node, nodes);
  take(p.node_owner, nodes);
  take(p.global_cell, cells);
  p.mesh.cells.resize(cells);
  for (auto& c : p.mesh.cells)
    for (int k = 0; k < K; ++k) c[k] = *at++;
  if (fixed) p.mesh.fixed.assign(at, at + nodes);
  p.mesh.points.resize(3, nodes);
  MPI_Recv(p.mesh.points.data(), 3 * nodes, MPI_DOUBLE, 0, kTagPiece, comm, MPI_STATUS_IGNORE);
  return p;
}

// Rank 0 does `work`; every rank learns whether it threw. Rank 0 rethrows (main prints the one
// line), the others return the same exit code silently; 0 when it succeeded.
int on_root(const parallel::Communicator& comm, const std::function<void()>& work) {
  std::exception_ptr error;
  int code = kExitOk;
  if (comm.rank() == 0) {
    try {
      work();
    } catch (const UsageError&) {
      error = std::current_exception();
      code = kExitUsage;
    } catch (...) {
      error = std::current_exception();
      code = kExitInputError;
    }
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, comm.comm());
  if (error) std::rethrow_exception(error);
  return code;
}

// What cannot run distributed, in one line; empty when the request can.
std::string not_distributed(const optimizers::OptimizeRequest& request, int ranks) {
  const std::string where = " cannot run distributed (mpirun -np " + std::to_string(ranks) + ")";
  const std::string& name = request.optimizer;
  const optimizers::OptimizerEntry entry = optimizers::optimizer_entry(name);
  if (name.rfind("nlopt:", 0) == 0) return "optimize: " + name + " is one of NLopt's serial algorithms and" + where + "; use paper-cg, lbfgs or worst-cg";
  if (entry.value.untangles_only) return "optimize: the untangling stage (" + name + ")" + where + "; untangle with one process";
  if (name == "laplace" || name == "smart-laplace" || name == "newton-colour")
    return "optimize: " + name + " moves one node at a time (Gauss-Seidel) and" + where + "; use paper-cg, lbfgs or worst-cg";
  if (name == "worst-cg" && optimizers::WorstCgSettings::parse(request.options.settings).presmooth_sweeps > 0)
    return "optimize: worst-cg's presmoothing moves one node at a time and" + where +
           "; add --settings '{\"presmooth_sweeps\": 0}' or use --optimizer paper-cg or lbfgs";
  if (request.polish_scaled_jacobian)
    return "optimize: the scaled-Jacobian polish (the fast preset's) moves one node at a time and" + where + "; add --no-sj-polish";
  if (request.boundary == optimizers::BoundaryMode::kSlide) return "optimize: --boundary slide" + where + "; use --boundary fixed";
  if (request.untangle == optimizers::UntangleMode::kAlways) return "optimize: --untangle always" + where;
  return "";
}

// mpirun ends the other ranks with SIGTERM (then SIGKILL) when one fails or it is interrupted:
// rank 0 says so in one line. OUT is written only after the last reduction, so it is not there.
extern "C" void on_job_ended(int) {
  static const char kLine[] = "hexshape: error: the distributed run was ended by mpirun (a rank failed or it was interrupted); nothing written\n";
  ssize_t ignored = write(STDERR_FILENO, kLine, sizeof kLine - 1);
  (void)ignored;
  _exit(kExitInputError);
}

long peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

template <class T>
std::vector<T> gather_one(const parallel::Communicator& comm, T value, MPI_Datatype type) {
  std::vector<T> all(comm.rank() == 0 ? comm.size() : 0);
  MPI_Gather(&value, 1, type, all.data(), 1, type, 0, comm.comm());
  return all;
}

template <int K>
int run_distributed(const parallel::Communicator& comm, const DistributedJob& job, mesh::CellMesh<K>* whole) {
  const bool root = comm.rank() == 0;
  parallel::Piece<K> piece;
  metrics::QualitySummary before;
  parallel::Partition partition;
  if (const int code = on_root(comm, [&] {
        before = metrics::summarize(*whole);
        if (before.tangled > 0 && job.request.untangle != optimizers::UntangleMode::kNever)
          throw InputError(job.input + ": " + std::to_string(before.tangled) +
                           " tangled cells: the untangling stage cannot run distributed; untangle with one process first");
        partition = parallel::partition_cells(*whole, comm.size());
      }))
    return code;
  if (root) {
    for (int part = 1; part < comm.size(); ++part)
      send_piece(parallel::make_piece(*whole, partition, part), part, comm.comm());
    piece = parallel::make_piece(*whole, partition, 0);
  } else {
    piece = receive_piece<K>(comm.comm());
  }
  const int cut_faces = partition.cut_faces;

  auto group = std::make_shared<MpiProcessGroup>(comm, piece);
  auto distribution = std::make_shared<optimizers::Distribution>();
  distribution->group = group;
  distribution->own_cells = piece.own_cells;
  distribution->owned.resize(piece.node_owner.size());
  for (std::size_t i = 0; i < piece.node_owner.size(); ++i) distribution->owned[i] = piece.node_owner[i] == comm.rank();

  optimizers::OptimizeRequest request = job.request;
  request.problem.distribution = distribution;
  if (request.problem.threads == 0) {
    // The cores of this node shared among its ranks.
    MPI_Comm node;
    MPI_Comm_split_type(comm.comm(), MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    int local = 1;
    MPI_Comm_size(node, &local);
    MPI_Comm_free(&node);
    request.problem.threads = std::max(1, omp_get_num_procs() / local);
  }

  // Every rank builds the problem and runs the optimizer: the same calls in the same order, so
  // an input error (a tangled cell that would move, a bad option) is raised on all of them.
  std::unique_ptr<optimizers::Problem> problem;
  try {
    problem = optimizers::make_problem(piece.mesh, request.metric, request.problem);
  } catch (const InputError&) {
    if (root) throw;
    return kExitInputError;
  }
  const std::unique_ptr<optimizers::Optimizer> optimizer = optimizers::make_optimizer(request.optimizer);
  Eigen::VectorXd x = problem->initial_point();
  const long reductions_before = comm.reductions(), exchanges_before = group->exchanges();
  optimizers::Summary summary;
  try {
    summary = optimizer->minimize(*problem, x, request.options);
  } catch (const std::exception& e) {
    // The other ranks may be waiting in a reduction: end them all.
    std::fprintf(stderr, "hexshape: error: rank %d: %s\n", comm.rank(), e.what());
    MPI_Abort(comm.comm(), kExitInputError);
  }
  const long reductions = comm.reductions() - reductions_before, exchanges = group->exchanges() - exchanges_before;

  // Rank 0 gathers the positions of the nodes each rank owns.
  const Eigen::Matrix3Xd points = problem->points_at(x.data());
  std::vector<int> ids;
  std::vector<double> coordinates;
  for (std::size_t i = 0; i < piece.global_node.size(); ++i)
    if (distribution->owned[i]) {
      ids.push_back(piece.global_node[i]);
      for (int d = 0; d < 3; ++d) coordinates.push_back(points(d, static_cast<Eigen::Index>(i)));
    }
  const std::vector<int> counts = gather_one(comm, static_cast<int>(ids.size()), MPI_INT);
  std::vector<int> offsets(counts.size() + 1, 0), coordinate_counts(counts.size()), coordinate_offsets(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r) {
    offsets[r + 1] = offsets[r] + counts[r];
    coordinate_counts[r] = 3 * counts[r];
    coordinate_offsets[r] = 3 * offsets[r];
  }
  std::vector<int> all_ids(root ? offsets.back() : 0);
  std::vector<double> all_coordinates(3 * all_ids.size());
  MPI_Gatherv(ids.data(), static_cast<int>(ids.size()), MPI_INT, all_ids.data(), counts.data(), offsets.data(), MPI_INT, 0,
              comm.comm());
  MPI_Gatherv(coordinates.data(), static_cast<int>(coordinates.size()), MPI_DOUBLE, all_coordinates.data(),
              coordinate_counts.data(), coordinate_offsets.data(), MPI_DOUBLE, 0, comm.comm());
  const std::vector<int> own_cells = gather_one(comm, piece.own_cells, MPI_INT);
  const std::vector<long> halo_bytes = gather_one(comm, group->bytes_per_exchange(), MPI_LONG);
  const std::vector<long> rss = gather_one(comm, peak_rss_kb(), MPI_LONG);
  const std::vector<double> cpu = gather_one(comm, summary.cpu_seconds, MPI_DOUBLE);
  if (!root) return summary.status == optimizers::Status::kInterrupted ? kExitInterrupted : kExitOk;

  const Eigen::Matrix3Xd start = whole->points;
  for (std::size_t i = 0; i < all_ids.size(); ++i)
    for (int d = 0; d < 3; ++d) whole->points(d, all_ids[i]) = all_coordinates[3 * i + d];
  optimizers::OptimizeResult result;
  result.before = before;
  result.summary = std::move(summary);
  result.shape_stage = true;
  result.active_cells = static_cast<int>(problem->total_active_cells());
  result.free_nodes = static_cast<int>(problem->total_variables() / 3);
  metrics::QualityAssessment after = metrics::assess(*whole);
  if (request.do_no_harm) {
    result.no_harm = optimizers::keep_no_worse(*whole, start, before, nullptr, after);
    if (result.no_harm->applied)
      result.summary.reason += (result.summary.reason.empty() ? "" : "; ") + result.no_harm->reason;
  }
  result.after = std::move(after.summary);
  result.after_cells = std::move(after.cells);
  write_optimized(*whole, result, job.output);
  if (!job.trace.empty()) optimizers::write_trace_csv(job.trace, result.summary.trace);
  if (job.json) {
    nlohmann::json j = optimizers::to_json(result);
    j["input"] = job.input;
    j["output"] = job.output;
    j["ranks"] = comm.size();
    j["elements_per_rank"] = own_cells;
    std::vector<double> rss_mb;
    for (long kb : rss) rss_mb.push_back(kb / 1024.0);
    const int iterations = std::max(1, result.summary.iterations);
    const long evaluations = std::max(1L, result.summary.evaluations);
    j["mpi"] = {{"cut_faces", cut_faces},
                {"reductions", reductions},
                {"reductions_per_iteration", static_cast<double>(reductions) / iterations},
                {"halo_exchanges", exchanges},
                {"halo_exchanges_per_evaluation", static_cast<double>(exchanges) / evaluations},
                {"halo_bytes_per_exchange", halo_bytes},
                {"cpu_seconds_per_rank", cpu},
                {"peak_rss_mb", rss_mb}};
    std::cout << j.dump(2) << "\n";
  } else if (!job.quiet) {
    std::fprintf(stderr, "distributed over %d ranks (METIS, %d cut faces)\n", comm.size(), cut_faces);
    print_summary(result, job.output);
  }
  return result.interrupted() ? kExitInterrupted : kExitOk;
}

}  // namespace

bool launched_by_mpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}

MpiSession::MpiSession(int* argc, char*** argv) {
  if (!launched_by_mpirun()) return;
  MPI_Init(argc, argv);
  g_mpi_started = true;
}

MpiSession::~MpiSession() {
  if (g_mpi_started) MPI_Finalize();
}

int mpi_size() {
  int size = 1;
  if (g_mpi_started) MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

int mpi_rank() {
  int rank = 0;
  if (g_mpi_started) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

std::optional<int> optimize_distributed(const DistributedJob& job) {
  if (!g_mpi_started) return std::nullopt;
  const parallel::Communicator comm;
  const std::string refusal = not_distributed(job.request, comm.size());
  if (!refusal.empty()) {
    if (comm.size() == 1) return std::nullopt;
    if (comm.rank() == 0) throw UsageError(refusal);
    return kExitUsage;
  }
  if (comm.rank() == 0 && comm.size() > 1) {
    struct sigaction action {};
    action.sa_handler = on_job_ended;
    sigemptyset(&action.sa_mask);
    sigaction(SIGTERM, &action, nullptr);
  }
  std::optional<InputMesh> input;
  int hex = 0;
  if (const int code = on_root(comm, [&] {
        input = load_mesh(job.input, job.kind, job.quiet || job.json, job.fixed_nodeset);
        hex = input->hex ? 1 : 0;
      }))
    return code;
  MPI_Bcast(&hex, 1, MPI_INT, 0, comm.comm());
  if (hex) return run_distributed<8>(comm, job, input ? &*input->hex : nullptr);
  return run_distributed<4>(comm, job, input ? &*input->quad : nullptr);
}

#endif

}  // namespace hexshape::cli
