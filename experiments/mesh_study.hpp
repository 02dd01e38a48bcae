#pragma once
// The "mesh-study" experiment type: mesh files × optimizers × boundary modes × metrics, each mesh
// optionally beside a published result (the same mesh optimized by someone else's method), every
// combination run through optimizers::optimize from the same input with the same base settings.
//
//   {"type": "mesh-study", "name": "real-meshes",
//    "meshes": [{"label": "dragon", "file": "$shared/meshes/real/livesu2015_dragon_in.mesh",
//                "published": {"file": "$shared/meshes/real/livesu2015_dragon_out.mesh",
//                              "by": "Livesu et al. 2015"}}],
//    "optimizers": ["worst-cg", {"name": "nlopt:LD_LBFGS", "settings": {}}],
//    "boundary": ["fixed", "slide"], "metrics": ["condition", "scaled-jacobian"],
//    "skip": [{"optimizer": "smart-laplace", "metric": "scaled-jacobian", "reason": "..."}],
//    "run": {"preset": "fast", "problem": {"p": 1.5}, "stop": {"max_evaluations": 1000}},
//    "outputs": {"meshes": true, "cells": true, "format": "vtu"}}
//
// "run" holds what an optimize spec's preset, problem and stop would (problem.boundary is the
// study's axis and may not be set there); a mesh's own "run" is merged over it (RFC 7386) for
// that mesh's runs. Each combination is validated as an optimize spec when
// the study is parsed, so a bad name or setting is refused before the first run.
//
// Each mesh is untangled once per boundary mode (optimizers::untangle_start; with slide, the
// surface the runs slide on comes with it) and every run of that mesh and mode starts from that
// untangled mesh (OptimizeRequest::start): the optimizers are compared from one start, and the
// untangling's time is the mesh's ("untangled": one record per mode), not each run's.
//
// Per mesh: the input's figures and the published mesh's (measured here, with the same quality
// code) with the published boundary's deviation from the input's surface. Per run: its outcome
// ("optimized", "cannot untangle" when the untangling stage left tangled cells, "interrupted", or
// "error" with the one-line message, which does not stop the study), tangled cells, min scaled
// Jacobian, worst and mean κ/3 (over untangled cells), the boundary deviation from the input's
// surface (two-sided vertex-to-surface, max and mean, fractions of the input's bounding-box
// diagonal; exactly what `optimize --json` reports with slide, computed the same way with fixed),
// wall and process CPU seconds of the optimize call, iterations, evaluations, do-no-harm.
//
// Files in the output folder: summary.csv (one row per run, and one per input and per published
// mesh), cells-<mesh>.csv (per-cell scaled Jacobian: the input, the published mesh when it has the
// same cells, each run), mesh-<run>.<format> (the result with per-cell quality and the point array
// boundary_distance) when outputs.meshes is true.
#include "experiments/mesh_source.hpp"
#include "experiments/run_context.hpp"
#include "experiments/spec.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hexshape::experiments {

struct StudyMesh {
  std::string label;              // names the mesh in tables and file names (a plain name)
  MeshSource source;
  std::optional<MeshSource> published;
  std::string published_by;       // who published it (free text)
  Json run = Json::object();      // merged over the study's "run" for this mesh's runs
};

struct StudyRun {
  int mesh = 0;                   // index into MeshStudySpec::meshes
  std::string optimizer, boundary, metric;
  RunSpec run;                    // the combination as an optimize run
};

struct MeshStudySpec {
  std::string name;
  std::vector<StudyMesh> meshes;
  std::vector<StudyRun> runs;     // mesh by mesh, then optimizer, boundary, metric
  Json skipped = Json::array();   // the combinations left out, each with its reason
  bool write_meshes = false, write_cells = true;
  std::string format = "vtu";
};

// Throws InputError naming the JSON path.
MeshStudySpec parse_mesh_study(const Json& raw, const std::filesystem::path& base_dir, const std::string& name);
// {"name", "status" (running | complete | interrupted), "meshes": [...], "runs": [...], "skipped",
//  "files"}; calls context.checkpoint after every run.
Json run_mesh_study(const MeshStudySpec& spec, const RunContext& context);

}  // namespace hexshape::experiments
