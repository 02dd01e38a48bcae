#pragma once
// Where an experiment's mesh comes from: a generator (structured hex box or quad rectangle with
// cells and extents, optionally with its interior nodes perturbed by a seeded random offset) or a
// mesh file. The spec's "mesh" object is read here; building the mesh happens at run time.
//
//   {"generator": "box", "cells": [10, 10, 10], "lo": [0, 0, 0], "hi": [1, 1, 1],
//    "perturb": {"amplitude": 0.3, "seed": 1}}
//   {"generator": "rectangle", "cells": [8, 8], "hi": [2, 1]}
//   {"file": "$shared/meshes/gmsh/cube_subdiv.vtk", "kind": "hex"}
//
// File paths are relative to the spec file's folder; a leading "$shared" is the shared folder
// (environment HEXSHAPE_SHARED_DIR, else the folder configured at build time).
#include "experiments/json_reader.hpp"
#include "mesh/cell_mesh.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>

namespace hexshape::experiments {

struct MeshSource {
  enum class Kind { kBox, kRectangle, kFile };
  Kind kind = Kind::kBox;
  std::vector<int> cells = {10, 10, 10};   // 3 for a box, 2 for a rectangle
  std::vector<double> lo = {0, 0, 0}, hi = {1, 1, 1};
  double amplitude = 0.0;                 // perturbation, fraction of the local edge length
  std::uint64_t seed = 1;
  int max_redraws = 100;
  std::string file;                       // as written in the spec
  std::filesystem::path resolved;         // the file to read
  std::string cell_kind = "auto";         // files: auto | hex | quad

  bool perturbed() const { return kind != Kind::kFile && amplitude > 0.0; }
  bool is_quad() const { return kind == Kind::kRectangle; }
  // "box 10x10x10 [0,1]^3 perturbed 0.3 seed 1", "cube_subdiv.vtk".
  std::string describe() const;
};

// The shared folder: HEXSHAPE_SHARED_DIR from the environment, else the build-time default.
std::filesystem::path shared_folder();
// "$shared/x" -> shared_folder()/x; relative paths against `base_dir`.
std::filesystem::path resolve_spec_path(const std::string& text, const std::filesystem::path& base_dir);

// Reads and checks a "mesh" object (a missing file is an error here, not at run time).
MeshSource read_mesh_source(ObjectReader& reader, const std::filesystem::path& base_dir);

// A built mesh, hex or quad; for a generator also the grid positions before any perturbation.
struct BuiltMesh {
  std::variant<mesh::HexMesh, mesh::QuadMesh> mesh;
  std::optional<Eigen::Matrix3Xd> unperturbed;
  double spacing = 0;  // generators: the smallest cell edge of the unperturbed grid (h)
  int perturbed_nodes = 0, redraws = 0, left_alone = 0;
};

BuiltMesh build_mesh(const MeshSource& source);

}  // namespace hexshape::experiments
