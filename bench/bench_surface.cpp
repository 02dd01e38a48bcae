// The sliding boundary's cost per iterate: projecting every sliding node of a real polycube mesh
// onto its patch or curve (CGAL AABB trees), building the surface model, and the two-sided
// surface deviation. Run: build/bin/bench_surface (needs the shared meshes).
#include "boundary/surface_model.hpp"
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

// One evaluation's projection of every sliding node (optimizers/node_map.hpp) from a point moved
// off its patch or curve.
void BM_ProjectSlidingNodes(benchmark::State& state) {
  const boundary::SurfaceModel model(dragon());
  std::vector<int> sliding;
  for (int v : boundary_nodes(dragon()))
    if (model.kind(v) == boundary::NodeKind::kSurface || model.kind(v) == boundary::NodeKind::kFeature) sliding.push_back(v);
  Eigen::Matrix3Xd moved = dragon().points, points = dragon().points;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> offset(-1e-3 * model.diagonal(), 1e-3 * model.diagonal());
  for (int v : sliding)
    for (int d = 0; d < 3; ++d) moved(d, v) += offset(rng);
  for (auto _ : state) {
    for (int v : sliding) points.col(v) = model.project(v, moved.col(v));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(sliding.size()));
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
