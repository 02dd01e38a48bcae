#pragma once
// `hexshape run` without the command line: reads an experiment file, validates it, dispatches
// on its "type", and keeps results.json in the output folder up to date (atomically, after
// every finished run) with the spec, provenance (version, git commit, machine), timings and the
// result. Other outputs (summary.csv, traces, meshes) are written by the experiment type.
#include "experiments/json_reader.hpp"
#include "experiments/runner.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>

namespace hexshape::experiments {

struct RunFileOptions {
  std::filesystem::path out_dir;  // required
  int threads = 0;
  bool quiet = false;
  const std::atomic<bool>* interrupt = nullptr;
};

struct RunFileOutcome {
  std::string status;  // complete | interrupted
  Json results;        // what results.json holds
};

// Throws InputError for a bad spec (before writing anything) or a failed run (after writing
// results.json with status "failed" and the finished runs).
RunFileOutcome run_experiment_file(const std::filesystem::path& spec_file, const RunFileOptions& options);

// An optimize experiment already parsed (e.g. built in memory by the reproductions), run like
// `hexshape run` runs a file: results.json beside the runner's outputs in options.out_dir.
ExperimentResult run_and_record(const ExperimentSpec& spec, RunnerOptions options);

// results.json: provenance and spec once, then the partial result at every write.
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
