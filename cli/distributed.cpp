#include "cli/distributed.hpp"

#include <cstdlib>

#ifdef HEXSHAPE_WITH_MPI
#include "cli/arguments.hpp"
#include "cli/distributed_surface.hpp"
#include "cli/interrupt.hpp"
#include "cli/mesh_input.hpp"
#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "mesh/pvtu.hpp"
#include "mesh/vtu.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"
#include "optimizers/sj_polish.hpp"
#include "optimizers/untangle_problem.hpp"
#include "optimizers/untangle_stage.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"
#include "parallel/partitioned_io.hpp"

#include <mpi.h>
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#endif

namespace hexshape::cli {

#ifndef HEXSHAPE_WITH_MPI

bool launched_by_mpirun() { return false; }
MpiSession::MpiSession(int*, char***) {}
MpiSession::~MpiSession() = default;
int mpi_size() { return 1; }
int mpi_rank() { return 0; }
std::optional<int> optimize_distributed(const DistributedJob&) { return std::nullopt; }
bool distribute_experiment(const experiments::ExperimentSpec&, experiments::RunContext&) { return false; }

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
  void sum_words(std::int64_t* words, int count) const override { comm_.sum(words, count); }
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
  ints.reserve(ints.size() + 2 * nodes + cells * (K + 2) + (p.mesh.has_fixed() ? nodes : 0));
  ints.insert(ints.end(), p.global_node.begin(), p.global_node.end());
  ints.insert(ints.end(), p.node_owner.begin(), p.node_owner.end());
  ints.insert(ints.end(), p.global_cell.begin(), p.global_cell.end());
  ints.insert(ints.end(), p.cell_owner.begin(), p.cell_owner.end());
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
  take(p.cell_owner, cells);
  p.mesh.cells.resize(cells);
  for (auto& c : p.mesh.cells)
    for (int k = 0; k < K; ++k) c[k] = *at++;
  if (fixed) p.mesh.fixed.assign(at, at + nodes);
  p.mesh.points.resize(3, nodes);
  MPI_Recv(p.mesh.points.data(), 3 * nodes, MPI_DOUBLE, 0, kTagPiece, comm, MPI_STATUS_IGNORE);
  return p;
}

// Runs `work`, keeping what it threw in `error`; returns the exit code it stands for.
int run_keeping_error(const std::function<void()>& work, std::exception_ptr& error) {
  try {
    work();
  } catch (const UsageError&) {
    error = std::current_exception();
    return kExitUsage;
  } catch (...) {
    error = std::current_exception();
    return kExitInputError;
  }
  return kExitOk;
}

// Rank 0 does `work`; every rank learns whether it threw. Rank 0 rethrows (main prints the one
// line), the others return the same exit code silently; 0 when it succeeded.
int on_root(const parallel::Communicator& comm, const std::function<void()>& work) {
  std::exception_ptr error;
  int code = comm.rank() == 0 ? run_keeping_error(work, error) : kExitOk;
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
  // worst-cg's presmoothing and the scaled-Jacobian polish sweep over node colours with one
  // halo exchange per colour (node_colouring.hpp); these three move one node at a time.
  if (name == "laplace" || name == "smart-laplace" || name == "newton-colour")
    return "optimize: " + name + " moves one node at a time (Gauss-Seidel) and" + where + "; use paper-cg, lbfgs or worst-cg";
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

// Every rank does `work`; when some threw, rank 0 throws the error of the lowest of them (its
// message sent to rank 0: main prints the one line there, and rank 0's exit code is the job's)
// and the others return the same exit code silently; 0 when all succeeded.
int on_every_rank(const parallel::Communicator& comm, const std::function<void()>& work) {
  std::exception_ptr error;
  const int own_code = run_keeping_error(work, error);
  int code = own_code;
  int reporter = error ? comm.rank() : comm.size();
  MPI_Allreduce(MPI_IN_PLACE, &code, 1, MPI_INT, MPI_MAX, comm.comm());
  MPI_Allreduce(MPI_IN_PLACE, &reporter, 1, MPI_INT, MPI_MIN, comm.comm());
  if (reporter == comm.size()) return kExitOk;
  std::string message;
  int code_of_reporter = kExitOk;
  if (reporter == comm.rank()) {
    code_of_reporter = own_code;
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      message = e.what();
    } catch (...) {
      message = "unknown error";
    }
  }
  int length = static_cast<int>(message.size());
  MPI_Bcast(&code_of_reporter, 1, MPI_INT, reporter, comm.comm());
  MPI_Bcast(&length, 1, MPI_INT, reporter, comm.comm());
  message.resize(length);
  MPI_Bcast(message.data(), length, MPI_CHAR, reporter, comm.comm());
  if (comm.rank() == 0) {
    if (reporter == 0) std::rethrow_exception(error);
    if (code_of_reporter == kExitUsage) throw UsageError(message);
    throw InputError(message);
  }
  return code;
}

// The summary metrics::summarize gives for the whole mesh, from every rank's own cells (the first
// own_cells of `cells`) and owned nodes. Minima, maxima and counts are exact; the sums behind the
// means and F are reduced across ranks, so they may differ from one process's in the last digits.
metrics::QualitySummary global_summary(const parallel::Communicator& comm, const std::vector<metrics::ElementQuality>& cells,
                                       int own_cells, int own_nodes) {
  metrics::QualitySummary s = metrics::summarize(std::vector<metrics::ElementQuality>{}, 0);
  constexpr int kStats = 4, kBins = 8;
  // sums: cells, nodes, tangled, then per statistic its count and sum, the sum of 1/shape, the bins.
  double sums[3 + 2 * kStats + 1 + kBins] = {};
  double maxima[2 * kStats];  // per statistic: -min, max
  std::fill(std::begin(maxima), std::end(maxima), -std::numeric_limits<double>::infinity());
  if (s.condition_histogram.size() != kBins) throw std::logic_error("global_summary: the histogram has changed");
  sums[0] = own_cells;
  sums[1] = own_nodes;
  for (int c = 0; c < own_cells; ++c) {
    const metrics::ElementQuality& q = cells[c];
    const double values[kStats] = {q.worst_condition, q.rms_condition, q.shape, q.scaled_jacobian};
    sums[2] += q.tangled;
    for (int k = 0; k < kStats; ++k) {
      if (q.tangled && k < 3) continue;  // condition, rms and shape are over untangled cells
      sums[3 + 2 * k] += 1;
      sums[4 + 2 * k] += values[k];
      maxima[2 * k] = std::max(maxima[2 * k], -values[k]);
      maxima[2 * k + 1] = std::max(maxima[2 * k + 1], values[k]);
    }
    if (q.tangled) continue;
    sums[3 + 2 * kStats] += 1.0 / q.shape;
    for (int b = 0; b < kBins; ++b)
      if (q.worst_condition < s.condition_histogram[b].hi) {
        sums[4 + 2 * kStats + b] += 1;
        break;
      }
  }
  comm.sum(sums, static_cast<int>(std::size(sums)));
  comm.max(maxima, static_cast<int>(std::size(maxima)));
  s.cells = static_cast<int>(sums[0]);
  s.nodes = static_cast<int>(sums[1]);
  s.tangled = static_cast<int>(sums[2]);
  metrics::Stats* stats[kStats] = {&s.condition, &s.rms_condition, &s.shape, &s.scaled_jacobian};
  for (int k = 0; k < kStats; ++k) {
    metrics::Stats& st = *stats[k];
    st.count = static_cast<int>(sums[3 + 2 * k]);
    st.min = st.count ? -maxima[2 * k] : std::nan("");
    st.max = st.count ? maxima[2 * k + 1] : std::nan("");
    st.mean = st.count ? sums[4 + 2 * k] / st.count : std::nan("");
  }
  s.objective = s.tangled > 0 || s.cells == 0 ? std::numeric_limits<double>::infinity() : sums[3 + 2 * kStats] / s.cells - 1.0;
  for (int b = 0; b < kBins; ++b) s.condition_histogram[b].count = static_cast<int>(sums[4 + 2 * kStats + b]);
  return s;
}

// Faces (quads: edges) between an own cell and a ghost cell of this piece, summed over the ranks:
// every cut face is seen by the two parts it separates.
template <int K>
int count_cut_faces(const parallel::Communicator& comm, const parallel::Piece<K>& piece) {
  constexpr int kFaces = K == 8 ? 6 : 4, kCorners = K == 8 ? 4 : 2;
  static constexpr int kQuadEdges[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  using Face = std::array<int, 4>;
  const auto face = [&](int c, int f) {
    Face out{-1, -1, -1, -1};
    for (int k = 0; k < kCorners; ++k) {
      const int corner = K == 8 ? mesh::kHexFaces[f][k] : kQuadEdges[f][k];
      out[k] = piece.mesh.cells[c][corner];
    }
    std::sort(out.begin(), out.begin() + kCorners);
    return out;
  };
  std::set<Face> ghost_faces;
  for (int c = piece.own_cells; c < piece.mesh.num_cells(); ++c)
    for (int f = 0; f < kFaces; ++f) ghost_faces.insert(face(c, f));
  long cut = 0;
  for (int c = 0; c < piece.own_cells; ++c)
    for (int f = 0; f < kFaces; ++f) cut += ghost_faces.count(face(c, f));
  return static_cast<int>(comm.sum(cut) / 2);
}

// One piece's optimization: the distribution, the problem and the optimizer's run, the same calls
// on every rank. code: an exit code when the problem could not be built (rank 0 has thrown).
struct PieceRun {
  int code = -1;
  std::shared_ptr<MpiProcessGroup> group;
  std::shared_ptr<optimizers::Distribution> distribution;
  std::optional<optimizers::UntangleResult> untangle;  // set when the untangling stage ran
  // The optimizer is an untangler (untangle, untangle-knupp, untangle-regularized): the untangling
  // stage alone ran, as optimize() runs it; no shape stage, do no harm or polish follows.
  bool untangle_only = false;
  // Boundary slide: the input's surface seen from the piece (its nodes released by the untangling
  // marked), and the piece's input points (the polish pulls far boundary nodes back to them).
  std::shared_ptr<const boundary::SurfaceModel> surface;
  Eigen::Matrix3Xd input_points;
  std::unique_ptr<optimizers::Problem> problem;
  // The node colours of the piece, shared by the presmoothing and the polish (computed once).
  std::shared_ptr<optimizers::NodeColourCache> colours = std::make_shared<optimizers::NodeColourCache>();
  Eigen::VectorXd x;
  optimizers::Summary summary;
  long reductions = 0, exchanges = 0;
  int threads = 1;
};

bool untangle_failed(const PieceRun& run) { return run.untangle && !run.untangle->success(); }

// An untangler's run that untangled: its summary is the stage's, as optimize() reports it.
optimizers::Summary untangled_summary(const PieceRun& run) {
  optimizers::Summary summary = run.untangle->summary;
  summary.reason = "untangled: " + summary.reason;
  return summary;
}

// `tangled`: the input's tangled cells over all ranks. When the untangling stage runs (as in
// optimize(): a tangled input, or --untangle always), every rank untangles its part together and
// piece.mesh becomes the untangled piece (its ghost nodes included); when it fails, nothing else
// runs. `qualities` are those of the input, used only when it was not untangled.
template <int K>
PieceRun optimize_piece(const parallel::Communicator& comm, optimizers::OptimizeRequest request, parallel::Piece<K>& piece,
                        const std::vector<metrics::ElementQuality>* qualities, int tangled,
                        std::optional<double> surface_diagonal = std::nullopt) {
  PieceRun run;
  run.group = std::make_shared<MpiProcessGroup>(comm, piece);
  run.distribution = std::make_shared<optimizers::Distribution>();
  run.distribution->group = run.group;
  run.distribution->own_cells = piece.own_cells;
  run.distribution->owned.resize(piece.node_owner.size());
  for (std::size_t i = 0; i < piece.node_owner.size(); ++i) run.distribution->owned[i] = piece.node_owner[i] == comm.rank();
  run.distribution->global_node = piece.global_node;
  run.distribution->global_cell = piece.global_cell;

  request.problem.distribution = run.distribution;
  request.problem.colours = run.colours;
  if (request.problem.threads == 0) {
    // The cores of this node shared among its ranks.
    MPI_Comm node;
    MPI_Comm_split_type(comm.comm(), MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    int local = 1;
    MPI_Comm_size(node, &local);
    MPI_Comm_free(&node);
    request.problem.threads = std::max(1, omp_get_num_procs() / local);
  }
  run.threads = request.problem.threads;

  if (request.boundary == optimizers::BoundaryMode::kSlide) {
    // The same error on every rank (a quad mesh, a boundary that is not a closed manifold).
    try {
      if constexpr (K == 4) {
        throw InputError("boundary slide: a quad mesh is a surface itself; its boundary stays fixed (use a hex mesh)");
      } else {
        run.surface = piece_surface(comm, piece, request.feature_angle, surface_diagonal);
        run.input_points = piece.mesh.points;
      }
    } catch (const InputError&) {
      if (comm.rank() == 0) throw;
      run.code = kExitInputError;
      return run;
    }
  }

  // A quad is tangled along its reference normal (a mirrored quad too, which the quality summary
  // does not count): counted as optimize() counts it, over the pieces.
  if constexpr (K == 4)
    if (request.untangle == optimizers::UntangleMode::kAuto) tangled = optimizers::count_tangled(piece.mesh, run.distribution);
  const long reductions_before = comm.reductions(), exchanges_before = run.group->exchanges();
  const std::unique_ptr<optimizers::Optimizer> optimizer = optimizers::make_optimizer(request.optimizer);
  const auto* untangler = dynamic_cast<const optimizers::UntangleOptimizer*>(optimizer.get());
  run.untangle_only = untangler != nullptr;
  const bool untangles = untangler || request.untangle == optimizers::UntangleMode::kAlways ||
                         (request.untangle == optimizers::UntangleMode::kAuto && tangled > 0);
  if (untangles) {
    optimizers::UntangleOptions u = request.untangling;
    u.time_limit = std::min(u.time_limit, request.options.time_limit);
    u.interrupt = request.options.interrupt;
    u.progress = request.options.progress;
    u.threads = request.problem.threads;
    u.distribution = run.distribution;
    try {
      if (run.surface || untangler) {
        // optimize()'s stage: with the boundary sliding its sequence of tries, for an untangler
        // its method; on the pieces together.
        optimizers::OptimizeRequest r = request;
        r.untangling.distribution = run.distribution;
        run.untangle = optimizers::untangle_stage(piece.mesh, r, untangler, run.surface);
      } else {
        run.untangle = optimizers::untangle(piece.mesh, u);
      }
    } catch (const InputError&) {
      // Raised on every rank alike, before any reduction of the stage (the settings, the kind of mesh).
      if (comm.rank() == 0) throw;
      run.code = kExitInputError;
      return run;
    }
    if (!run.untangle->success()) {
      run.summary = run.untangle->summary;
      run.reductions = comm.reductions() - reductions_before;
      run.exchanges = run.group->exchanges() - exchanges_before;
      return run;
    }
    if (untangler) {
      run.summary = untangled_summary(run);
      run.reductions = comm.reductions() - reductions_before;
      run.exchanges = run.group->exchanges() - exchanges_before;
      return run;
    }
    request.options.time_limit -= run.untangle->summary.wall_seconds;
    qualities = nullptr;
  }

  // Every rank builds the problem and runs the optimizer: the same calls in the same order, so
  // an input error (a tangled cell that would move, a bad option) is raised on all of them.
  request.problem.surface = run.surface;
  try {
    run.problem = optimizers::make_problem(
        piece.mesh, request.metric, request.problem,
        qualities ? std::optional<std::vector<metrics::ElementQuality>>(*qualities) : std::nullopt);
  } catch (const InputError&) {
    if (comm.rank() == 0) throw;
    run.code = kExitInputError;
    return run;
  }
  run.x = run.problem->initial_point();
  // The counters of the shape stage alone (the untangling stage's are in its own figures).
  const long shape_reductions = comm.reductions(), shape_exchanges = run.group->exchanges();
  try {
    run.summary = optimizer->minimize(*run.problem, run.x, request.options);
  } catch (const std::exception& e) {
    // The other ranks may be waiting in a reduction: end them all.
    std::fprintf(stderr, "hexshape: error: rank %d: %s\n", comm.rank(), e.what());
    MPI_Abort(comm.comm(), kExitInputError);
  }
  run.reductions = comm.reductions() - shape_reductions;
  run.exchanges = run.group->exchanges() - shape_exchanges;
  return run;
}

// The figures every rank contributes, then (rank 0) the JSON or the summary on stderr.
template <int K>
int report(const parallel::Communicator& comm, const DistributedJob& job, optimizers::OptimizeResult& result,
           const PieceRun& run, const parallel::Piece<K>& piece, int cut_faces, const char* io) {
  const std::vector<int> own_cells = gather_one(comm, piece.own_cells, MPI_INT);
  const std::vector<long> halo_bytes = gather_one(comm, run.group->bytes_per_exchange(), MPI_LONG);
  const std::vector<long> rss = gather_one(comm, peak_rss_kb(), MPI_LONG);
  const std::vector<double> cpu = gather_one(comm, run.summary.cpu_seconds, MPI_DOUBLE);
  if (comm.rank() != 0) return run.summary.status == optimizers::Status::kInterrupted ? kExitInterrupted : kExitOk;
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
    j["mpi"] = {{"io", io},
                {"cut_faces", cut_faces},
                {"reductions", run.reductions},
                {"reductions_per_iteration", static_cast<double>(run.reductions) / iterations},
                {"halo_exchanges", run.exchanges},
                {"halo_exchanges_per_evaluation", static_cast<double>(run.exchanges) / evaluations},
                {"halo_bytes_per_exchange", halo_bytes},
                {"cpu_seconds_per_rank", cpu},
                {"peak_rss_mb", rss_mb}};
    std::cout << j.dump(2) << "\n";
  } else if (!job.quiet) {
    std::fprintf(stderr, "distributed over %d ranks (METIS, %d cut faces; %s)\n", comm.size(), cut_faces, io);
    print_summary(result, job.output);
  }
  return result.interrupted() ? kExitInterrupted : kExitOk;
}

// The piece's cell qualities with the summary over all ranks (each its own cells and nodes).
template <int K>
metrics::QualityAssessment assess_piece(const parallel::Communicator& comm, const parallel::Piece<K>& piece) {
  int own_nodes = 0;
  for (int owner : piece.node_owner) own_nodes += owner == comm.rank();
  metrics::QualityAssessment a = metrics::assess(piece.mesh);
  a.summary = global_summary(comm, a.cells, piece.own_cells, own_nodes);
  return a;
}

// After the shape stage, on every rank: the piece at the result (its ghost nodes from their
// owners), do no harm's search against `start` (every rank moves its piece by the same t: the
// decisions read reduced summaries only), then the scaled-Jacobian polish over node colours,
// which moves the nodes the single process's polish moves. The problem is freed first (as the
// single process does before the polish). Returns the piece's assessment, its summary reduced.
template <int K>
metrics::QualityAssessment finish_piece(const parallel::Communicator& comm, const optimizers::OptimizeRequest& request, PieceRun& run,
                                        parallel::Piece<K>& piece, const metrics::QualitySummary* start,
                                        optimizers::OptimizeResult& result) {
  const auto assess = [&] { return assess_piece(comm, piece); };
  result.active_cells = static_cast<int>(run.problem->total_active_cells());
  result.free_nodes = static_cast<int>(run.problem->total_variables() / 3);
  const Eigen::Matrix3Xd start_points = piece.mesh.points;
  Eigen::Matrix3Xd end = run.problem->points_at(run.x.data());
  run.problem.reset();
  run.group->exchange(end);
  piece.mesh.points = end;
  metrics::QualityAssessment after = assess();
  if (request.do_no_harm && start) {
    // As optimize()'s: the sliding nodes of a partial move projected back onto their patch or curve.
    const boundary::SurfaceModel* surface = run.surface.get();
    const auto move_to = [&](double t) {
      piece.mesh.points = t == 0.0 ? start_points : Eigen::Matrix3Xd(start_points + t * (end - start_points));
      if (surface && t != 0.0)
        for (int v = 0; v < piece.mesh.num_points(); ++v) {
          const boundary::NodeKind k = surface->kind(v);
          if (k == boundary::NodeKind::kSurface || k == boundary::NodeKind::kFeature)
            piece.mesh.points.col(v) = surface->project(v, piece.mesh.points.col(v));
        }
    };
    const auto place = [&](double t) {
      move_to(t);
      return assess();
    };
    result.no_harm = optimizers::keep_no_worse(place, move_to, *start, after);
    if (result.no_harm->applied) result.summary.reason += (result.summary.reason.empty() ? "" : "; ") + result.no_harm->reason;
  }
  if constexpr (K == 8) {
    if (request.polish_scaled_jacobian && after.summary.tangled == 0) {
      optimizers::SjPolishOptions polish;
      polish.distribution = run.distribution;
      polish.colours = run.colours;
      polish.threads = run.threads;
      if (run.surface) {
        polish.surface = run.surface;
        polish.off_surface = request.surface_tolerance;
        polish.max_displacement = request.max_boundary_displacement;
        polish.max_deviation = optimizers::surface_deviation_bound(request);
        polish.anchor = &run.input_points;
      }
      polish.time_limit = request.options.time_limit - result.summary.wall_seconds;
      polish.interrupt = request.options.interrupt;
      const optimizers::SjPolishReport& p = *(result.sj_polish = optimizers::polish_scaled_jacobian(piece.mesh, polish));
      if (p.moves > 0) after = assess();
      result.summary.reason += (result.summary.reason.empty() ? "" : "; ") + optimizers::describe(p);
    }
  }
  return after;
}

// The untangling stage failed: as one process, rank 0 prints the JSON (no output) or the summary,
// then the error line; nothing is written. `after`: the best mesh reached (rank 0's is used).
int report_untangle_failure(const parallel::Communicator& comm, const DistributedJob& job, optimizers::OptimizeResult& result,
                            const PieceRun& run, const metrics::QualitySummary& after) {
  const std::vector<int> own_cells = gather_one(comm, run.distribution->own_cells, MPI_INT);
  const optimizers::UntangleResult& u = *run.untangle;
  const int code = u.summary.status == optimizers::Status::kInterrupted ? kExitInterrupted : kExitUntangleFailed;
  // The others exit 0 and rank 0's code is mpirun's: another rank's non-zero exit first would make
  // mpirun end rank 0 while it reports.
  if (comm.rank() != 0) return kExitOk;
  result.summary = u.summary;
  result.summary.reason = "could not untangle: " + u.summary.reason;
  result.after = after;
  if (job.json) {
    nlohmann::json j = optimizers::to_json(result);
    j["input"] = job.input;
    j["output"] = nullptr;
    j["ranks"] = comm.size();
    j["elements_per_rank"] = own_cells;
    j["mpi"] = {{"reductions", run.reductions}, {"halo_exchanges", run.exchanges}};
    std::cout << j.dump(2) << "\n";
  } else if (!job.quiet) {
    print_summary(result, std::string());
  }
  std::cerr << "hexshape: error: could not untangle " << job.input << ": " << u.summary.reason
            << "; nothing written (a distributed run writes no partial result)\n";
  return code;
}

// The positions (`points`, of the piece's nodes) of the nodes each rank owns, written into the
// whole mesh: on rank 0 only (`whole` null elsewhere), or with `everyone` on every rank.
template <int K>
void gather_owned_points(const parallel::Communicator& comm, const parallel::Piece<K>& piece, const optimizers::Distribution& d,
                         const Eigen::Matrix3Xd& points, mesh::CellMesh<K>* whole, bool everyone) {
  std::vector<int> ids;
  std::vector<double> coordinates;
  for (std::size_t i = 0; i < piece.global_node.size(); ++i)
    if (d.owned[i]) {
      ids.push_back(piece.global_node[i]);
      for (int k = 0; k < 3; ++k) coordinates.push_back(points(k, static_cast<Eigen::Index>(i)));
    }
  const int mine = static_cast<int>(ids.size());
  std::vector<int> counts(comm.size());
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.comm());
  std::vector<int> offsets(counts.size() + 1, 0), coordinate_counts(counts.size()), coordinate_offsets(counts.size());
  for (std::size_t r = 0; r < counts.size(); ++r) {
    offsets[r + 1] = offsets[r] + counts[r];
    coordinate_counts[r] = 3 * counts[r];
    coordinate_offsets[r] = 3 * offsets[r];
  }
  const bool receives = everyone || comm.rank() == 0;
  std::vector<int> all_ids(receives ? offsets.back() : 0);
  std::vector<double> all_coordinates(3 * all_ids.size());
  if (everyone) {
    MPI_Allgatherv(ids.data(), mine, MPI_INT, all_ids.data(), counts.data(), offsets.data(), MPI_INT, comm.comm());
    MPI_Allgatherv(coordinates.data(), 3 * mine, MPI_DOUBLE, all_coordinates.data(), coordinate_counts.data(),
                   coordinate_offsets.data(), MPI_DOUBLE, comm.comm());
  } else {
    MPI_Gatherv(ids.data(), mine, MPI_INT, all_ids.data(), counts.data(), offsets.data(), MPI_INT, 0, comm.comm());
    MPI_Gatherv(coordinates.data(), 3 * mine, MPI_DOUBLE, all_coordinates.data(), coordinate_counts.data(),
                coordinate_offsets.data(), MPI_DOUBLE, 0, comm.comm());
  }
  for (std::size_t i = 0; i < all_ids.size(); ++i)
    for (int k = 0; k < 3; ++k) whole->points(k, all_ids[i]) = all_coordinates[3 * i + k];
}

// Boundary slide: the surface's figures as one process reports them (its nodes counted once, by
// their owners) and the deviation of `whole` (the result, gathered) from `input`, on rank 0 or,
// with `everyone` (every rank holds both), on every rank.
template <int K>
void report_boundary(const parallel::Communicator& comm, const optimizers::OptimizeRequest& request, const PieceRun& run,
                     const mesh::CellMesh<K>* input, const mesh::CellMesh<K>* whole, optimizers::OptimizeResult& result,
                     bool everyone = false) {
  if (!run.surface) return;
  const boundary::SurfaceModel& surface = *run.surface;
  double counts[3] = {0.0, 0.0, 0.0};  // corners, sliding, released
  for (std::size_t v = 0; v < run.distribution->owned.size(); ++v) {
    if (!run.distribution->owned[v]) continue;
    const boundary::NodeKind k = surface.kind(static_cast<int>(v));
    counts[0] += k == boundary::NodeKind::kCorner;
    counts[1] += k == boundary::NodeKind::kSurface || k == boundary::NodeKind::kFeature;
    counts[2] += k == boundary::NodeKind::kReleased;
  }
  comm.sum(counts, 3);
  optimizers::BoundaryReport b;
  b.feature_angle = request.feature_angle;
  b.patches = surface.num_patches();
  b.curves = surface.num_curves();
  b.corners = static_cast<int>(counts[0]);
  b.sliding_nodes = static_cast<int>(counts[1]);
  b.released_nodes = static_cast<int>(counts[2]);
  if constexpr (K == 8)
    if (everyone || comm.rank() == 0) b.deviation = boundary::surface_deviation(*input, *whole);
  result.boundary = std::move(b);
}

// One optimize run of a distributed `hexshape run`: every rank holds the same whole mesh (each
// built it from the spec), partitions it the same way (METIS, fixed seed) and runs the steps of
// `mpirun hexshape optimize` on its piece with the others (untangling, the shape stage, do no
// harm, the polish; with slide the surface of the whole boundary from the gathered faces, as
// there), then receives every rank's positions, so every rank returns the same result: the
// single process's (the sums are exact and the colour passes move the same nodes).
template <int K>
optimizers::OptimizeResult optimize_replicated(const parallel::Communicator& comm, mesh::CellMesh<K>& mesh,
                                               const optimizers::OptimizeRequest& request) {
  if (const std::string refusal = not_distributed(request, comm.size()); !refusal.empty()) throw InputError(refusal);
  optimizers::OptimizeResult result;
  metrics::QualityAssessment initial = metrics::assess(mesh);
  result.before = initial.summary;
  if (request.keep_input_cells) result.before_cells = initial.cells;
  result.target_matrix = request.problem.target_matrix;
  parallel::Piece<K> piece = parallel::make_piece(mesh, parallel::partition_cells(mesh, comm.size()), comm.rank());
  result.elements_per_rank.resize(comm.size());
  MPI_Allgather(&piece.own_cells, 1, MPI_INT, result.elements_per_rank.data(), 1, MPI_INT, comm.comm());
  // Boundary slide: the deviation is measured against the input, the surface's diagonal is the
  // whole mesh's (its unused points too), as one process takes them.
  std::optional<mesh::CellMesh<K>> input;
  std::optional<double> diagonal;
  if (request.boundary == optimizers::BoundaryMode::kSlide) {
    input = mesh;
    if constexpr (K == 8) diagonal = whole_mesh_diagonal(mesh);
  }
  const mesh::CellMesh<K>* input_mesh = input ? &*input : nullptr;

  PieceRun run = optimize_piece(comm, request, piece, nullptr, initial.summary.tangled, diagonal);
  // Rank 0 has thrown what every rank met; the others' message is not printed.
  if (run.code >= 0) throw InputError("the distributed run failed (rank 0 says why)");
  result.untangle = run.untangle;
  if (run.untangle) gather_owned_points(comm, piece, *run.distribution, piece.mesh.points, &mesh, true);
  const auto finish = [&](metrics::QualityAssessment after) {
    result.after = std::move(after.summary);
    result.after_cells = std::move(after.cells);
    report_boundary(comm, request, run, input_mesh, &mesh, result, true);
  };
  if (untangle_failed(run)) {
    result.summary = run.untangle->summary;
    result.summary.reason = "could not untangle: " + run.untangle->summary.reason;
    finish(metrics::assess(mesh));
    return result;
  }
  if (run.untangle_only) {
    result.summary = run.summary;
    finish(metrics::assess(mesh));
    return result;
  }
  // Do no harm compares with the start's summary (the untangled mesh's when untangling ran).
  const metrics::QualitySummary start_summary = run.untangle ? metrics::summarize(mesh) : initial.summary;
  result.summary = run.summary;
  result.shape_stage = true;
  finish_piece(comm, request, run, piece, &start_summary, result);
  gather_owned_points(comm, piece, *run.distribution, piece.mesh.points, &mesh, true);
  finish(metrics::assess(mesh));
  return result;
}

constexpr const char* kScattered = "rank 0 reads, scatters, gathers and writes";
constexpr const char* kPerRank = "per-rank pieces";

template <int K>
int run_distributed(const parallel::Communicator& comm, const DistributedJob& job, mesh::CellMesh<K>* whole) {
  const bool root = comm.rank() == 0;
  parallel::Piece<K> piece;
  metrics::QualitySummary before;
  parallel::Partition partition;
  if (const int code = on_root(comm, [&] {
        before = metrics::summarize(*whole);
        partition = parallel::partition_cells(*whole, comm.size());
      }))
    return code;
  int tangled = before.tangled;
  MPI_Bcast(&tangled, 1, MPI_INT, 0, comm.comm());
  if (root) {
    for (int part = 1; part < comm.size(); ++part)
      send_piece(parallel::make_piece(*whole, partition, part), part, comm.comm());
    piece = parallel::make_piece(*whole, partition, 0);
  } else {
    piece = receive_piece<K>(comm.comm());
  }
  int cut_faces = partition.cut_faces;
  MPI_Bcast(&cut_faces, 1, MPI_INT, 0, comm.comm());
  // Boundary slide: the deviation is measured against the input, as one process does, and the
  // surface's diagonal is the whole file's (its unused points too), as one process takes it.
  std::optional<mesh::CellMesh<K>> input;
  std::optional<double> diagonal;
  if (job.request.boundary == optimizers::BoundaryMode::kSlide) {
    double d = 0.0;
    if (root) {
      input = *whole;
      if constexpr (K == 8) d = whole_mesh_diagonal(*whole);
    }
    MPI_Bcast(&d, 1, MPI_DOUBLE, 0, comm.comm());
    diagonal = d;
  }

  PieceRun run = optimize_piece(comm, job.request, piece, nullptr, tangled, diagonal);
  if (run.code >= 0) return run.code;
  optimizers::OptimizeResult result;
  result.before = before;
  result.untangle = run.untangle;
  // Rank 0 gathers into the whole mesh the positions of the nodes each rank owns.
  const auto gather_points = [&](const Eigen::Matrix3Xd& points) { gather_owned_points(comm, piece, *run.distribution, points, whole, false); };
  if (untangle_failed(run)) {
    gather_points(piece.mesh.points);  // the best mesh reached
    metrics::QualitySummary after;
    if (root) after = metrics::summarize(*whole);
    report_boundary(comm, job.request, run, input ? &*input : nullptr, whole, result);
    return report_untangle_failure(comm, job, result, run, after);
  }
  // Do no harm compares with the start's summary (the untangled mesh's when untangling ran),
  // reduced from the pieces (its minima and maxima, which decide, are rank 0's exactly).
  result.summary = run.summary;
  if (!run.untangle_only) {
    std::optional<metrics::QualitySummary> start;
    if (job.request.do_no_harm) start = assess_piece(comm, piece).summary;
    result.shape_stage = true;
    finish_piece(comm, job.request, run, piece, start ? &*start : nullptr, result);
  }
  gather_points(piece.mesh.points);
  report_boundary(comm, job.request, run, input ? &*input : nullptr, whole, result);
  if (root) {
    metrics::QualityAssessment after = metrics::assess(*whole);
    result.after = std::move(after.summary);
    result.after_cells = std::move(after.cells);
    write_optimized(*whole, result, job.output);
  }
  return report(comm, job, result, run, piece, cut_faces, kScattered);
}

// IN is a .pvtu of hexshape partition with one piece per rank and OUT a .pvtu: rank r reads piece
// r (its own cells and their ghost layer) and writes piece r of OUT; rank 0 writes OUT's index
// after every piece is in place. The quality summaries, do-no-harm's decisions and the figures
// are reduced, so no rank ever holds more than its piece.
template <int K>
int run_pieces(const parallel::Communicator& comm, const DistributedJob& job, parallel::Piece<K> piece) {
  const bool root = comm.rank() == 0;
  const auto assess = [&] { return assess_piece(comm, piece); };
  const metrics::QualityAssessment input = assess();
  const int cut_faces = count_cut_faces(comm, piece);

  PieceRun run = optimize_piece(comm, job.request, piece, &input.cells, input.summary.tangled);
  if (run.code >= 0) return run.code;
  optimizers::OptimizeResult result;
  result.before = input.summary;
  result.untangle = run.untangle;
  if (untangle_failed(run)) return report_untangle_failure(comm, job, result, run, assess().summary);
  result.summary = run.summary;
  // Where the shape stage started: the untangled piece when untangling ran.
  const auto shape_stage = [&] {
    const metrics::QualitySummary start_summary = run.untangle ? assess().summary : input.summary;
    result.shape_stage = true;
    return finish_piece(comm, job.request, run, piece, &start_summary, result);
  };
  const metrics::QualityAssessment after = run.untangle_only ? assess() : shape_stage();
  result.after = after.summary;

  std::vector<mesh::PvtuArray> point_arrays, cell_arrays;
  if (const int code = on_every_rank(comm, [&] {
        if (root) {
          // An old index would name a mix of old and new pieces if a piece failed to write.
          std::error_code ignored;
          std::filesystem::remove(job.output, ignored);
        }
        mesh::WriteOptions options = parallel::piece_arrays(piece);
        options.cell_fields = metrics::quality_fields(after.cells);
        mesh::write_vtu(mesh::pvtu_piece_path(job.output, comm.rank()), piece.mesh, options);
        if (root) {
          point_arrays = mesh::pvtu_point_arrays(piece.mesh, options);
          cell_arrays = mesh::pvtu_cell_arrays(options);
        }
      }))
    return code;
  if (const int code = on_root(comm, [&] { mesh::write_pvtu_index(job.output, comm.size(), comm.size() > 1 ? 1 : 0, point_arrays, cell_arrays); }))
    return code;
  return report(comm, job, result, run, piece, cut_faces, kPerRank);
}

bool has_extension(const std::string& path, const char* extension) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == extension;
}

// Whether the job reads and writes per-rank pieces (run_pieces); decided on rank 0. Any doubt
// (the index unreadable, pieces not one per rank or not hexshape partition's) leaves the job to
// the path that reads the whole file on rank 0, which reports a bad input as one process would.
bool reads_per_rank(const parallel::Communicator& comm, const DistributedJob& job) {
  int yes = 0;
  // Boundary slide measures the deviation on the gathered whole mesh: through rank 0.
  const bool slide = job.request.boundary == optimizers::BoundaryMode::kSlide;
  if (comm.rank() == 0 && !slide && job.fixed_nodeset.empty() && has_extension(job.input, ".pvtu") && has_extension(job.output, ".pvtu")) {
    try {
      const mesh::PvtuIndex index = mesh::read_pvtu_index(job.input);
      yes = static_cast<int>(index.pieces.size()) == comm.size() && parallel::lists_partition_arrays(index);
    } catch (const InputError&) {
      yes = 0;
    }
  }
  MPI_Bcast(&yes, 1, MPI_INT, 0, comm.comm());
  return yes != 0;
}

int run_per_rank(const parallel::Communicator& comm, const DistributedJob& job) {
  if (job.kind != "auto" && job.kind != "hex" && job.kind != "quad") {
    if (comm.rank() != 0) return kExitUsage;
    throw UsageError("--kind: expected auto, hex or quad, got '" + job.kind + "'");
  }
  parallel::AnyPiece any;
  const int want = job.kind == "hex" ? 8 : job.kind == "quad" ? 4 : 0;
  if (const int code = on_every_rank(comm, [&] { any = parallel::read_partitioned_piece_any(job.input, comm.rank(), want); }))
    return code;
  int kinds[2] = {any.hex ? 1 : 0, any.hex ? -1 : 0};  // max of hex, max of -hex
  MPI_Allreduce(MPI_IN_PLACE, kinds, 2, MPI_INT, MPI_MAX, comm.comm());
  if (kinds[0] == 1 && kinds[1] == 0) {
    if (comm.rank() != 0) return kExitInputError;
    throw InputError(job.input + ": some pieces hold hexahedra and others quadrilaterals; pass --kind hex or --kind quad");
  }
  if (any.hex) return run_pieces<8>(comm, job, std::move(*any.hex));
  return run_pieces<4>(comm, job, std::move(*any.quad));
}

// `mpirun hexshape optimize` once its request is known to be distributed: the exit code of this
// rank (a non-zero one on the other ranks only mirrors what rank 0 reports).
int run_job(const parallel::Communicator& comm, const DistributedJob& job) {
  if (comm.rank() == 0 && comm.size() > 1) {
    struct sigaction action {};
    action.sa_handler = on_job_ended;
    sigemptyset(&action.sa_mask);
    sigaction(SIGTERM, &action, nullptr);
  }
  if (reads_per_rank(comm, job)) return run_per_rank(comm, job);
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
  if (refusal.empty() || comm.size() > 1) {
    // mpirun ends the job as soon as one rank exits non-zero, and rank 0 may still be printing
    // its error or report then (its SIGTERM handler would add a second line, "ended by mpirun"):
    // the ranks that print nothing exit 0, so that the job's exit code is the reporting rank's.
    int code = kExitOk;
    if (refusal.empty()) {
      code = run_job(comm, job);
    } else if (comm.rank() == 0) {
      throw UsageError(refusal);
    }
    return comm.rank() == 0 ? code : kExitOk;
  }
  return std::nullopt;
}

bool distribute_experiment(const experiments::ExperimentSpec& spec, experiments::RunContext& context) {
  if (!g_mpi_started || mpi_size() == 1) return false;
  const auto comm = std::make_shared<const parallel::Communicator>();
  const std::string where = " (mpirun -np " + std::to_string(comm->size()) + ")";
  if (spec.type != "optimize")
    throw UsageError("run: an experiment of type '" + spec.type + "' is not distributed" + where +
                     "; only optimize experiments are (run it without mpirun)");
  for (std::size_t i = 0; i < spec.runs.size(); ++i)
    if (const std::string refusal = not_distributed(spec.runs[i].request, comm->size()); !refusal.empty())
      throw UsageError("run: run " + std::to_string(i) + (spec.runs[i].label.empty() ? "" : " (" + spec.runs[i].label + ")") +
                       ": " + refusal.substr(refusal.find(": ") + 2));
  if (comm->rank() != 0) {
    context.out_dir.clear();  // rank 0 writes every file
    context.quiet = true;
  }
  context.optimize_hex = [comm](mesh::HexMesh& m, const optimizers::OptimizeRequest& r) { return optimize_replicated(*comm, m, r); };
  context.optimize_quad = [comm](mesh::QuadMesh& m, const optimizers::OptimizeRequest& r) { return optimize_replicated(*comm, m, r); };
  context.stop_requested = [comm, flag = context.interrupt] {
    double stop = flag && flag->load() ? 1.0 : 0.0;
    comm->max(&stop, 1);
    return stop > 0.0;
  };
  return true;
}

#endif

}  // namespace hexshape::cli
