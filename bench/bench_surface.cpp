// The sliding boundary's cost per iterate: projecting every sliding node of a real polycube mesh
// onto its patch or curve (CGAL AABB trees), building the surface model, and the two-sided
// surface deviation. Run: build/bin/bench_surface (needs the shared meshes).
#include "boundary/sliding_map.hpp"
#include "boundary/surface_deviation.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/topology.hpp"

#include <benchmark/benchmark.h>

#include <random>

namespace {

using namespace hexshape;

const mesh::HexMesh& dragon() {
  static const mesh::HexMesh m =
      mesh::take_hex_mesh(mesh::read_mesh_file(HEXSHAPE_SHARED_DIR "/meshes/real/livesu2015_dragon_out.mesh"));
  return m;
}

std::vector<int> boundary_nodes(const mesh::HexMesh& m) {
  const auto t = mesh::build_topology(m);
  std::vector<int> nodes;
  for (int v = 0; v < m.num_points(); ++v)
    if (t.boundary_node[v]) nodes.push_back(v);
  return nodes;
}

void BM_BuildSurfaceModel(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(boundary::SurfaceModel(dragon()));
  state.counters["boundary_nodes"] = static_cast<double>(boundary_nodes(dragon()).size());
}
BENCHMARK(BM_BuildSurfaceModel)->Unit(benchmark::kMillisecond);

// One iterate's projection of every sliding node from a point moved off its patch.
void BM_ProjectSlidingNodes(benchmark::State& state) {
  const boundary::SurfaceModel model(dragon());
  boundary::SlidingMap map(model, boundary_nodes(dragon()));
  Eigen::Matrix3Xd points = dragon().points;
  map.rebase(points);
  std::vector<double> u(map.num_variables());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> offset(-1e-3 * model.diagonal(), 1e-3 * model.diagonal());
  for (double& x : u) x = offset(rng);
  for (auto _ : state) {
    map.apply(u.data(), points);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(map.nodes().size()));
}
BENCHMARK(BM_ProjectSlidingNodes)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SurfaceDeviation(benchmark::State& state) {
  const mesh::HexMesh in =
      mesh::take_hex_mesh(mesh::read_mesh_file(HEXSHAPE_SHARED_DIR "/meshes/real/livesu2015_dragon_in.mesh"));
  for (auto _ : state) benchmark::DoNotOptimize(boundary::surface_deviation(in, dragon()));
}
BENCHMARK(BM_SurfaceDeviation)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
