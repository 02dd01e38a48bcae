// The objective F and F + gradient over a whole mesh (the benchmark grids, no culling, no floor),
// 1 and 2 threads. Items processed are hexes. And the setup a run pays once per mesh: the node
// colouring of the colour passes, the problem (topology, culling, gather lists).
#include "bench/benchmark_grid.hpp"
#include "optimizers/node_colouring.hpp"
#include "optimizers/problem.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace hexshape;

void objective(benchmark::State& state, bool gradient) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const mesh::HexMesh m = bench::benchmark_grid(n);
  optimizers::ProblemOptions options;
  options.cull = false;
  options.floor = 0.0;
  options.threads = threads;
  auto problem = optimizers::make_problem(m, "condition", options);
  const Eigen::VectorXd x = problem->initial_point();
  Eigen::VectorXd g(x.size());
  for (auto _ : state)
    benchmark::DoNotOptimize(gradient ? problem->value_and_gradient(x.data(), g.data()) : problem->value(x.data()));
  state.SetItemsProcessed(state.iterations() * m.num_cells());
  state.counters["hexes"] = m.num_cells();
  state.counters["threads"] = threads;
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {10, 20, 40, 60, 100})
    for (int t : {1, 2}) b->Args({n, t});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

void node_colours(benchmark::State& state) {
  const mesh::HexMesh m = bench::benchmark_grid(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(optimizers::mesh_node_colours<8>(m.cells, m.num_points(), nullptr).count);
  state.SetItemsProcessed(state.iterations() * m.num_points());
}

void problem_setup(benchmark::State& state) {
  const mesh::HexMesh m = bench::benchmark_grid(static_cast<int>(state.range(0)));
  optimizers::ProblemOptions options;
  options.threads = static_cast<int>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(optimizers::make_problem(m, "condition", options)->num_variables());
  state.SetItemsProcessed(state.iterations() * m.num_cells());
}

BENCHMARK(node_colours)->Arg(40)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(problem_setup)->Args({40, 1})->Args({100, 1})->Args({100, 2})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(objective, value, false)->Apply(sizes);
BENCHMARK_CAPTURE(objective, value_and_gradient, true)->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
