// Whole runs on the benchmark grids (n = 10, 20, 40, 60, 100): time from the perturbed grid to
// worst-corner kappa/3 < 2, and to worst-corner kappa/3 < 1.0001 (converged), per optimizer
// configuration, with 2 threads (`threads` argument). Mesh generation is outside the timing;
// file reading and writing are measured separately by the CLI timings in bench/README.md.
#include "bench/benchmark_grid.hpp"
#include "optimizers/optimize.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace hexshape;

struct Configuration {
  const char* name;
  const char* optimizer;
  bool paper;      // the paper's floor p^2 and culling; otherwise floor 0, no culling
  bool converges;  // also timed to kappa/3 < 1.0001 (Laplace's fixed-point sweeps crawl there)
};

// A run that has not reached the target by then reports reached = 0 (status time-limit).
constexpr double kTimeLimit = 300.0;

const Configuration kConfigurations[] = {
    {"fast", "worst-cg", false, true},
    {"paper-cg-analytic", "paper-cg", true, true},
    {"paper-cg-plain", "paper-cg", false, true},
    {"lbfgs", "lbfgs", false, true},
    {"newton-colour", "newton-colour", false, true},
    {"smart-laplace", "smart-laplace", false, false},
    {"laplace", "laplace", false, false},
};

void whole_run(benchmark::State& state, Configuration config, double target) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const mesh::HexMesh start = bench::benchmark_grid(n);
  optimizers::OptimizeRequest request;
  request.optimizer = config.optimizer;
  request.problem.p = target;
  request.problem.threads = threads;
  request.options.time_limit = kTimeLimit;
  if (!config.paper) {
    request.problem.floor = 0.0;
    request.problem.cull = false;
  }
  optimizers::OptimizeResult result;
  for (auto _ : state) {
    state.PauseTiming();
    mesh::HexMesh m = start;
    state.ResumeTiming();
    result = optimizers::optimize(m, request);
  }
  state.counters["hexes"] = start.num_cells();
  state.counters["iterations"] = result.summary.iterations;
  state.counters["evaluations"] = static_cast<double>(result.summary.evaluations);
  state.counters["worst_after"] = result.after.condition.max;
  state.counters["reached"] = result.after.condition.max < target;
  state.SetLabel(optimizers::to_string(result.summary.status));
}

int register_all() {
  for (const auto& config : kConfigurations)
    for (double target : {2.0, 1.0001}) {
      if (target < 2.0 && !config.converges) continue;
      const std::string name = std::string("run/") + config.name + (target == 2.0 ? "/to_2" : "/to_1.0001");
      auto* b = benchmark::RegisterBenchmark(name.c_str(), whole_run, config, target);
      for (int n : {10, 20, 40, 60, 100}) b->Args({n, 2});
      b->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
    }
  return 0;
}
const int registered = register_all();

}  // namespace

BENCHMARK_MAIN();
