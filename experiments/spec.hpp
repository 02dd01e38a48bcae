#pragma once
// An experiment as data (schema and examples: experiments/README.md). Loading a spec validates
// all of it before anything runs: the sweep is expanded and every point, with every repetition
// seed, is read strictly (unknown keys, wrong types, out-of-range values, missing files,
// unknown metric or optimizer names, optimizer settings the optimizer rejects), each error a
// one-line InputError naming the JSON path.
//
// Top level: name, description, type, label, preset, mesh, metric, optimizer, problem, stop,
// sweep, repetitions, outputs. A run starts from its preset (optimizers/presets.hpp: optimizer,
// floor, culling, gradient); "optimizer" and the problem's "floor", "cull" and "gradient"
// override it. `type` selects what runs (experiment_types.hpp); "optimize" (the
// default) is read here, other types read their own keys. The spec is parsed once; what runs
// it gets this typed ExperimentSpec.
#include "experiments/json_reader.hpp"
#include "experiments/mesh_source.hpp"
#include "optimizers/optimize.hpp"

#include <any>
#include <filesystem>
#include <string>
#include <vector>

namespace hexshape::experiments {

// The preset of a spec without "preset": "paper" (paper-cg, the metric's floor, culling, analytic
// gradient) is what every spec got before presets existed, so the experiment files keep giving
// the same numbers. The CLI's `hexshape optimize` starts from "fast" instead.
inline constexpr const char* kDefaultPreset = "paper";

struct Outputs {
  bool summary = true;               // summary.csv
  bool trace = true;                 // trace-<run>.csv
  std::string meshes = "none";       // none | final | initial-and-final
  std::string format = "vtu";        // vtu | vtk
};

// One run: a sweep point with one repetition seed, fully resolved.
struct RunSpec {
  int point = 0;            // index of the sweep point
  int repetition = 0;
  std::optional<std::uint64_t> seed;  // the repetition's seed, when repetitions are used
  std::string label;        // from the point's "label", else the values the sweep set
  Json parameters;          // path -> value for what the sweep and repetition set
  Json resolved;            // the point's full JSON (what the run used)
  MeshSource mesh;
  optimizers::OptimizeRequest request;
};

struct ExperimentSpec {
  std::string name;
  std::string description;
  std::string type = "optimize";
  Json raw;                           // the spec as written
  std::filesystem::path source;       // the spec file (empty when parsed from memory)
  std::filesystem::path base_dir;     // relative paths resolve here
  // optimize:
  std::vector<RunSpec> runs;
  Outputs outputs;
  int points = 0;
  int repetitions = 1;
  // Other types: their typed spec (LevelSetSpec, ConvexitySpec, SegmentSpec, ...).
  std::any study;
};

// Parses and validates, through the type's parse (experiment_types.hpp). `base_dir` resolves
// relative file paths; `name_fallback` names an experiment without "name".
ExperimentSpec parse_experiment(const Json& spec, const std::filesystem::path& base_dir,
                                const std::string& name_fallback = "experiment");
// The file's JSON; a syntax error names the file, line and column.
Json read_experiment_json(const std::filesystem::path& file);
// read_experiment_json, then parse_experiment (relative paths against the file's folder, the
// file name for a missing "name").
ExperimentSpec load_experiment(const std::filesystem::path& file);

// The "optimize" type's parse: runs, outputs, points and repetitions from spec.raw.
void parse_optimize(ExperimentSpec& spec);

}  // namespace hexshape::experiments
