#pragma once
// Runs an optimization experiment: for every run of a validated spec (sweep point x repetition)
// builds the mesh, optimizes through optimizers::optimize, measures
// what the optimizer does not (the objective without its floor over the same culled list, node
// displacement, distance to the unperturbed grid), and writes the outputs the spec asks for:
// summary.csv, trace-<run>.csv, meshes. Every file is written atomically and rewritten after each
// run, so an interruption or a failure leaves complete files describing the finished runs.
#include "experiments/mesh_source.hpp"
#include "experiments/run_context.hpp"
#include "experiments/spec.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hexshape::experiments {

struct RunRecord {
  std::string id;  // "000", "001", ... (files: trace-<id>.csv, mesh-<id>.vtu)
  RunSpec run;
  optimizers::OptimizeResult result;
  bool interrupted = false;
  std::optional<double> unfloored_initial, unfloored_final;  // F with floor 0 over the culled list
  double max_displacement = 0;             // max |x_final - x_initial| over nodes
  std::optional<double> grid_distance_max, grid_distance_rms;  // to the unperturbed grid
  double spacing = 0;                      // generators: h, the smallest cell edge of the grid
  bool quad = false;                       // the mesh built has quads (a file read with kind auto too)
  double seconds = 0;                      // the whole run, mesh building included
  std::vector<std::string> files;
  std::optional<BuiltMesh> initial_mesh, final_mesh;  // with RunContext::keep_meshes
};

struct ExperimentResult {
  std::string status = "complete";  // complete | interrupted | failed
  std::string error;
  std::vector<RunRecord> runs;
  double seconds = 0;
};

// Writes summary.csv, traces and meshes to context.out_dir (none when empty) and calls
// context.checkpoint after every run. Throws InputError (after writing what finished, with
// status "failed") when a run fails.
ExperimentResult run_experiment(const ExperimentSpec& spec, const RunContext& context);

Json run_to_json(const RunRecord& record);
// {"status", "error", "points", "repetitions", "runs": [...]} (the optimize part of results.json).
Json result_to_json(const ExperimentSpec& spec, const ExperimentResult& result);
// One row per run; the header names every column.
std::string summary_csv(const ExperimentResult& result);

}  // namespace hexshape::experiments
