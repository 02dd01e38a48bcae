// Reading and writing the benchmark grids as legacy VTK and VTU, ASCII and binary (base64 for
// VTU), through the same entry points as the CLI (read_mesh_file, write_mesh). Reports the file's
// MB/s (bytes_per_second) and seconds per million hexes (s_per_Mhex). Files go to a scratch
// folder under the system's temporary directory (TMPDIR), removed at exit; the page cache holds
// them, so this times parsing and formatting, not the disk.
#include "bench/benchmark_grid.hpp"
#include "mesh/mesh_file.hpp"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

namespace {

using namespace hexshape;

struct Scratch {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hexshape-bench-io-" + std::to_string(::getpid()));
  Scratch() { std::filesystem::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

Scratch& scratch() {
  static Scratch s;
  return s;
}

const mesh::HexMesh& grid(int n) {
  static std::map<int, mesh::HexMesh> grids;
  auto it = grids.find(n);
  if (it == grids.end()) it = grids.emplace(n, bench::benchmark_grid(n)).first;
  return it->second;
}

std::filesystem::path file_for(int n, const char* ext, bool binary) {
  return scratch().dir / ("grid" + std::to_string(n) + (binary ? "-bin" : "-ascii") + ext);
}

void report(benchmark::State& state, int hexes, std::uintmax_t bytes) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes));
  state.counters["hexes"] = hexes;
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["s_per_Mhex"] =
      benchmark::Counter(hexes / 1e6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void write(benchmark::State& state, const char* ext, bool binary) {
  const int n = static_cast<int>(state.range(0));
  const mesh::HexMesh& m = grid(n);
  const auto path = file_for(n, ext, binary);
  mesh::WriteOptions options;
  options.binary = binary;
  for (auto _ : state) mesh::write_mesh(path, m, options);
  report(state, m.num_cells(), std::filesystem::file_size(path));
}

void read(benchmark::State& state, const char* ext, bool binary) {
  const int n = static_cast<int>(state.range(0));
  const mesh::HexMesh& m = grid(n);
  const auto path = file_for(n, ext, binary);
  mesh::WriteOptions options;
  options.binary = binary;
  mesh::write_mesh(path, m, options);
  for (auto _ : state) {
    mesh::MeshFile f = mesh::read_mesh_file(path);
    if (f.hexes.size() != m.cells.size()) throw std::runtime_error(path.string() + ": read back a different mesh");
    benchmark::DoNotOptimize(f.points.data());
  }
  report(state, m.num_cells(), std::filesystem::file_size(path));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {40, 100}) b->Arg(n);
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK_CAPTURE(write, vtk_ascii, ".vtk", false)->Apply(sizes);
BENCHMARK_CAPTURE(read, vtk_ascii, ".vtk", false)->Apply(sizes);
BENCHMARK_CAPTURE(write, vtk_binary, ".vtk", true)->Apply(sizes);
BENCHMARK_CAPTURE(read, vtk_binary, ".vtk", true)->Apply(sizes);
BENCHMARK_CAPTURE(write, vtu_ascii, ".vtu", false)->Apply(sizes);
BENCHMARK_CAPTURE(read, vtu_ascii, ".vtu", false)->Apply(sizes);
BENCHMARK_CAPTURE(write, vtu_binary, ".vtu", true)->Apply(sizes);
BENCHMARK_CAPTURE(read, vtu_binary, ".vtu", true)->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
