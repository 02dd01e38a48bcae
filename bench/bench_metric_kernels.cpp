// Metric kernels: corner distortion with and without gradient, and whole-hex sums (the element
// objective over the metric's eight lanes), per metric.
// Items processed are corners (corner benchmarks) or hexes (hex_sum benchmarks).
#include "mesh/generators.hpp"
#include "metrics/element_objective.hpp"
#include "metrics/quality.hpp"
#include "metrics/registry.hpp"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using namespace hexshape;

std::vector<Eigen::Matrix3d> random_corners(int count) {
  mesh::SplitMix64 rng(3);
  std::vector<Eigen::Matrix3d> corners(count);
  for (auto& T : corners) {
    T.setIdentity();
    for (int i = 0; i < 9; ++i) T.data()[i] += rng.uniform(-0.3, 0.3);
  }
  return corners;
}

std::vector<double> random_hexes(int count) {
  mesh::SplitMix64 rng(4);
  const double cube[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  std::vector<double> x(24 * count);
  for (int e = 0; e < count; ++e)
    for (int i = 0; i < 24; ++i) x[24 * e + i] = cube[i] + rng.uniform(-0.15, 0.15);
  return x;
}

void corner_value(benchmark::State& state, const std::string& name, bool gradient) {
  const auto metric = metrics::make_metric(name);
  const auto corners = random_corners(1024);
  Eigen::Matrix3d g;
  for (auto _ : state)
    for (const auto& T : corners) benchmark::DoNotOptimize(metric->corner(T, gradient ? &g : nullptr));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(corners.size()));
}

// exponent != 1: worst-cg's stages, sum of (mu / scale)^exponent.
void hex_sums(benchmark::State& state, const std::string& name, bool gradient, double exponent) {
  const auto metric = metrics::make_metric(name);
  const int count = 1024;
  const auto x = random_hexes(count);
  std::vector<double> sums(count), grads(24 * count);
  const metrics::ElementObjective element(*metric, 0.0, metrics::Power{exponent, exponent == 1.0 ? 1.0 : 1.7});
  for (auto _ : state) {
    for (int e = 0; e < count; ++e)
      sums[e] = element.hex(x.data() + 24 * e, gradient ? grads.data() + 24 * e : nullptr);
    benchmark::DoNotOptimize(sums.data());
  }
  state.SetItemsProcessed(state.iterations() * count);
}

// The quality of a whole hex (worst and RMS corner condition, scaled Jacobian, shape), as reports,
// monitors and output arrays compute it: all eight corners on SIMD lanes.
void hex_quality(benchmark::State& state) {
  const int count = 1024;
  const auto x = random_hexes(count);
  for (auto _ : state)
    for (int e = 0; e < count; ++e)
      benchmark::DoNotOptimize(metrics::hex_quality(Eigen::Map<const Eigen::Matrix<double, 3, 8>>(x.data() + 24 * e)));
  state.SetItemsProcessed(state.iterations() * count);
}
BENCHMARK(hex_quality);

const char* kNames[] = {"condition", "mean-ratio", "modified-winslow", "inverse-condition"};

int register_all() {
  for (const char* n : kNames) {
    const std::string name = n;
    benchmark::RegisterBenchmark(("corner/" + name + "/value").c_str(), corner_value, name, false);
    benchmark::RegisterBenchmark(("corner/" + name + "/gradient").c_str(), corner_value, name, true);
    benchmark::RegisterBenchmark(("hex_sum/" + name + "/value").c_str(), hex_sums, name, false, 1.0);
    benchmark::RegisterBenchmark(("hex_sum/" + name + "/gradient").c_str(), hex_sums, name, true, 1.0);
  }
  // worst-cg's stages raise each corner's mu to q = 2, 4, ..., 32.
  for (const bool gradient : {false, true})
    for (const double q : {2.0, 8.0, 32.0})
      benchmark::RegisterBenchmark(("hex_sum_power/condition/q" + std::to_string(int(q)) + (gradient ? "/gradient" : "/value")).c_str(),
                                   hex_sums, std::string("condition"), gradient, q);
  return 0;
}
const int registered = register_all();

}  // namespace

BENCHMARK_MAIN();
