#pragma once
// What a run of an experiment is given besides its spec: where to write, how many threads, how
// loud, the Ctrl-C flag, and who is told after each finished piece. One struct for `hexshape run`,
// the experiment types and the reproductions, passed on as it is.
#include "mesh/cell_mesh.hpp"
#include "optimizers/optimize.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <functional>

namespace hexshape::experiments {

struct RunContext {
  std::filesystem::path out_dir;  // where files go; empty: write no files
  int threads = 0;                // for runs whose spec leaves problem.threads at 0; 0 = all
  bool quiet = false;             // no progress on stderr
  const std::atomic<bool>* interrupt = nullptr;  // set by SIGINT: stop at the next iteration
  bool keep_meshes = false;       // optimize: keep initial and final meshes in the records
  // Called with the partial result after each finished piece (a run of an optimize experiment),
  // so results.json keeps what was done when the experiment is interrupted or fails.
  std::function<void(const nlohmann::json& partial)> checkpoint;
  // Set by a distributed `hexshape run` (cli/distributed.hpp): every process runs the experiment,
  // the optimize runs go through these instead of optimizers::optimize, and whether to stop
  // before the next run is decided by all processes together. Unset: one process.
  std::function<optimizers::OptimizeResult(mesh::HexMesh&, const optimizers::OptimizeRequest&)> optimize_hex;
  std::function<optimizers::OptimizeResult(mesh::QuadMesh&, const optimizers::OptimizeRequest&)> optimize_quad;
  std::function<bool()> stop_requested;
};

}  // namespace hexshape::experiments
