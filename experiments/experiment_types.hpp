#pragma once
// What an experiment spec's "type" runs: a table keyed by type name. "optimize" (the default) is
// the runner of runner.hpp. Other studies ("level-set", "convexity", ...) are functions that take
// the spec JSON and return their result JSON; add them to the table in experiment_types.cpp (or
// register one at run time) and `hexshape run` dispatches to them.
#include "experiments/json_reader.hpp"

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace hexshape::experiments {

struct ExperimentContext {
  std::filesystem::path out_dir;        // where to write files (empty: write nothing)
  std::filesystem::path spec_dir;       // relative paths in the spec resolve here
  int threads = 0;                      // 0: all
  bool quiet = false;                   // no progress on stderr
  const std::atomic<bool>* interrupt = nullptr;  // set by SIGINT: stop at the next iteration
  // Writes results.json (atomically) with the partial result so far; types with long runs call
  // it after each finished piece so an interruption keeps what was done.
  std::function<void(const Json& partial)> checkpoint;
};

struct ExperimentType {
  std::string description;
  // Throws InputError naming the JSON path; called before anything runs. May be empty.
  std::function<void(const Json& spec, const std::filesystem::path& spec_dir)> validate;
  // Returns the result JSON (it becomes "result" in results.json). A result with
  // "interrupted": true makes `hexshape run` exit 130.
  std::function<Json(const Json& spec, const ExperimentContext& context)> run;
};

// nullptr when unknown.
const ExperimentType* find_experiment_type(const std::string& name);
// Throws std::invalid_argument when the name is taken.
void register_experiment_type(const std::string& name, ExperimentType type);
std::vector<std::string> experiment_type_names();

}  // namespace hexshape::experiments
