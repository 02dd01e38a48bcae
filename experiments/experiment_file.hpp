#pragma once
// `hexshape run` without the command line: runs a parsed experiment through its type and keeps
// results.json in the output folder up to date (atomically, after every finished run) with the
// spec, provenance (version, git commit, machine), timings and the result. Other outputs
// (summary.csv, traces, meshes) are written by the experiment type.
#include "experiments/json_reader.hpp"
#include "experiments/run_context.hpp"
#include "experiments/runner.hpp"
#include "experiments/spec.hpp"

#include <chrono>
#include <filesystem>
#include <string>

namespace hexshape::experiments {

struct RunOutcome {
  std::string status;  // complete | interrupted
  Json results;        // what results.json holds
};

// Runs `spec` (any type) with results.json in context.out_dir (none when empty). Throws
// InputError for a failed run, after writing results.json with status "failed" and what finished.
RunOutcome record_experiment(const ExperimentSpec& spec, RunContext context);
// load_experiment (which validates everything, so a bad spec writes nothing), then record_experiment.
RunOutcome run_experiment_file(const std::filesystem::path& spec_file, const RunContext& context);

// An optimize experiment (e.g. built in memory by the reproductions) run like `hexshape run` runs
// one, returning the records themselves: results.json beside the runner's outputs in
// context.out_dir.
ExperimentResult run_and_record(const ExperimentSpec& spec, RunContext context);

// results.json: provenance and spec once, then the partial result at every write. Writes nothing
// when out_dir is empty.
class ResultsWriter {
 public:
  ResultsWriter(std::filesystem::path out_dir, const ExperimentSpec& spec, int threads_option);
  // status: running | complete | interrupted | failed. Optimize results are merged at the top
  // level ("runs", ...); other types' results go under "result".
  Json write(const Json& partial, const std::string& status);
  bool written() const { return written_; }

 private:
  std::filesystem::path out_dir_;
  bool optimize_;
  Json head_;
  std::chrono::steady_clock::time_point start_;
  bool written_ = false;
};

}  // namespace hexshape::experiments
