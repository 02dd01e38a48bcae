#pragma once
// `mpirun -np N hexshape optimize IN OUT [options]`: the same command over N processes. Rank 0
// reads the mesh, partitions its cells with METIS and sends each rank its piece (own cells, one
// ghost layer; parallel/partition.hpp); every rank optimizes its own free nodes with the same
// optimizer, every decision reduced over all ranks (optimizers/distribution.hpp); rank 0 gathers
// the positions, applies do-no-harm and writes OUT through a temporary file, and prints the
// summary or the JSON (with "ranks", "elements_per_rank" and "mpi": the reductions and halo
// traffic). Progress on stderr comes from rank 0 only.
//
// When IN is a .pvtu of `hexshape partition` with one piece per rank and OUT a .pvtu, no rank
// holds the whole mesh: rank r reads piece r, the summaries and do-no-harm's trials are reduced
// from each rank's own cells, rank r writes piece r of OUT and rank 0 the index after every piece
// is in place ("mpi": {"io": "per-rank pieces"}).
//
// A tangled input is untangled first, distributed the same way (optimizers/untangle_problem.hpp),
// and so is the untangling stage alone (the untangling optimizers).
// --boundary slide: every rank builds the whole input boundary's surface model from the gathered
// boundary faces (distributed_surface.hpp); through rank 0 only (the deviation is measured on the
// gathered mesh). Not distributed (refused with one line under np > 1; with one process under
// mpirun they run as without it): NLopt's serial algorithms and the node-by-node smoothers. An error is printed by rank 0 alone (a piece's error met by another
// rank is sent to it), and only rank 0 exits non-zero: mpirun's exit code is its code, and no
// rank's early exit makes mpirun end rank 0 while it reports.
#include "cli/commands.hpp"
#include "experiments/run_context.hpp"
#include "experiments/spec.hpp"
#include "optimizers/optimize.hpp"

#include <optional>
#include <string>

namespace hexshape::cli {

// Started by mpirun (Open MPI's or a PMI launcher's environment). Without MPI compiled in: false.
bool launched_by_mpirun();

// MPI_Init in the constructor and MPI_Finalize in the destructor, when launched by mpirun.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// Processes of the MPI run (1 when not under mpirun) and this one's rank.
int mpi_size();
int mpi_rank();

struct DistributedJob {
  std::string input, output, kind, fixed_nodeset, trace;
  bool json = false, quiet = false;
  optimizers::OptimizeRequest request;
};

// The exit code of the distributed run; nullopt when it should run as a single process (one
// process under mpirun and a request that is not distributed).
std::optional<int> optimize_distributed(const DistributedJob& job);

// `mpirun -np N hexshape run EXP.json` (N > 1): sets the context's hooks so that every run of an
// optimize experiment is distributed over the N processes, each of which runs the whole
// experiment (the same meshes, the same runs, the same decisions) while rank 0 alone writes and
// prints; each run is `mpirun hexshape optimize`'s on the pieces (slide too), whose result every
// rank then receives. Throws UsageError (one line) for another experiment type or a run whose request is not
// distributed. False (nothing set) on one process.
bool distribute_experiment(const experiments::ExperimentSpec& spec, experiments::RunContext& context);

// Shared with the single-process command (command_optimize.cpp).
void print_summary(const optimizers::OptimizeResult& r, const std::string& output);
template <int K>
void write_optimized(const mesh::CellMesh<K>& mesh, const optimizers::OptimizeResult& result, const std::string& output);

}  // namespace hexshape::cli
