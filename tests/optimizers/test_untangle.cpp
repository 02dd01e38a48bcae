// untangle(): the shared tangled meshes end untangled with both methods, random tangled grids
// untangle at (a conservative bound below) the measured rate, boundary and fixed nodes never
// move, meshes that cannot be untangled with their boundary fixed are reported and not looped
// on, and optimize() untangles first unless told not to.
#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/untangle.hpp"
#include "tests/optimizers/test_untangle_meshes.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>

namespace hexshape::testing {
namespace {

using optimizers::UntangleMethod;
using optimizers::UntangleOptions;
using optimizers::Status;
using optimizers::outcome;

template <int K>
mesh::CellMesh<K> read_shared(const std::string& relative) {
  mesh::MeshFile file = mesh::read_mesh_file(shared_mesh(relative));
  if constexpr (K == 8) return mesh::take_hex_mesh(std::move(file));
  else return mesh::take_quad_mesh(std::move(file));
}

// Nodes that must not move: on a boundary face, or flagged fixed.
template <int K>
std::vector<int> pinned_nodes(const mesh::CellMesh<K>& m) {
  const auto topology = mesh::build_topology(m);
  const auto free = mesh::free_nodes(m, topology);
  std::vector<int> pinned;
  for (int v = 0; v < m.num_points(); ++v)
    if (free.index[v] < 0) pinned.push_back(v);
  return pinned;
}

template <int K>
void expect_untangles(const std::string& relative, UntangleMethod method) {
  mesh::CellMesh<K> m = read_shared<K>(relative);
  const mesh::CellMesh<K> original = m;
  UntangleOptions options;
  options.method = method;
  const optimizers::UntangleResult r = optimizers::untangle(m, options);
  SCOPED_TRACE(relative + " with " + optimizers::to_string(method));
  EXPECT_EQ(outcome(r), "untangled") << r.summary.reason;
  EXPECT_GT(r.before.tangled_cells, 0);
  EXPECT_EQ(r.after.tangled_cells, 0);
  EXPECT_EQ(optimizers::count_tangled(m), 0);
  EXPECT_EQ(metrics::summarize(m).tangled, 0);
  EXPECT_GT(r.after.min_determinant, 0.0);
  for (int v : pinned_nodes(original)) ASSERT_TRUE(m.points.col(v) == original.points.col(v)) << "node " << v << " moved";
}

TEST(Untangle, SharedTangledHexMeshes) {
  for (auto method : {UntangleMethod::kAuto, UntangleMethod::kKnupp, UntangleMethod::kRegularized}) {
    expect_untangles<8>("mesquite/pave2.e.vtk", method);
    expect_untangles<8>("mesquite/hex_5_tangled.vtk", method);
  }
}

TEST(Untangle, SharedTangledQuadMeshes) {
  for (auto method : {UntangleMethod::kAuto, UntangleMethod::kKnupp, UntangleMethod::kRegularized}) {
    expect_untangles<4>("mesquite/quads/tangled_quad.vtk", method);
    expect_untangles<4>("mesquite/quads/inverted-hole-1.vtk", method);
  }
}

TEST(Untangle, SharedMeshCountsAsInTheReadme) {
  // The README's counts: 4 of 2704 and 36 of 125 tangled.
  EXPECT_EQ(optimizers::count_tangled(read_shared<8>("mesquite/pave2.e.vtk")), 4);
  EXPECT_EQ(optimizers::count_tangled(read_shared<8>("mesquite/hex_5_tangled.vtk")), 36);
  // Along the reference normals the count agrees with the quality report on every shared mesh
  // but inverted-hole-1, whose 32 free nodes sit inside the hole: 24 of its cells are mirrored
  // whole (positive in their own plane), 4 more have a negative corner.
  for (const auto& path : shared_meshes()) {
    mesh::MeshFile file = mesh::read_mesh_file(path);
    int ours, report;
    if (!file.hexes.empty()) {
      const mesh::HexMesh m = mesh::take_hex_mesh(std::move(file));
      ours = optimizers::count_tangled(m);
      report = metrics::summarize(m).tangled;
    } else {
      const mesh::QuadMesh m = mesh::take_quad_mesh(std::move(file));
      ours = optimizers::count_tangled(m);
      report = metrics::summarize(m).tangled;
    }
    if (path.filename() == "inverted-hole-1.vtk") {
      EXPECT_EQ(ours, 28);
      EXPECT_EQ(report, 4);
    } else {
      EXPECT_EQ(ours, report) << path;
    }
  }
}

// Measured over seeds 1..100 at 4^3 and 6^3 hexes and 8^2 and 16^2 quads, interior nodes moved
// by up to 0.6-1.0 h per coordinate: every tangled grid untangled with every method (and with
// offsets up to 2 h; Knupp starts failing near 5 h, the regularized method does not). The bound
// asserted leaves room for platform differences in rounding.
struct RateCase {
  UntangleMethod method;
  double min_rate;
};

TEST(Untangle, RandomTangledGridsUntangleAtTheMeasuredRate) {
  for (const RateCase& c : {RateCase{UntangleMethod::kAuto, 0.97}, RateCase{UntangleMethod::kRegularized, 0.97},
                            RateCase{UntangleMethod::kKnupp, 0.95}}) {
    for (int n : {4, 6}) {
      int tangled = 0, untangled = 0;
      for (int seed = 1; seed <= 100; ++seed) {
        const double a = 0.6 + 0.1 * (seed % 5);
        mesh::HexMesh m = tangled_box(n, a, seed);
        const mesh::HexMesh original = m;
        if (optimizers::count_tangled(m) == 0) continue;
        ++tangled;
        UntangleOptions options;
        options.method = c.method;
        const auto r = optimizers::untangle(m, options);
        if (r.success() && optimizers::count_tangled(m) == 0) ++untangled;
        for (int v : pinned_nodes(original)) ASSERT_TRUE(m.points.col(v) == original.points.col(v));
      }
      ASSERT_GE(tangled, 90) << "the perturbation should tangle almost every grid";
      EXPECT_GE(untangled, c.min_rate * tangled)
          << optimizers::to_string(c.method) << " on " << n << "^3: " << untangled << " of " << tangled;
    }
    for (int n : {8, 16}) {
      int tangled = 0, untangled = 0;
      for (int seed = 1; seed <= 100; ++seed) {
        mesh::QuadMesh m = tangled_rectangle(n, 0.6 + 0.1 * (seed % 5), seed);
        if (optimizers::count_tangled(m) == 0) continue;
        ++tangled;
        UntangleOptions options;
        options.method = c.method;
        const auto r = optimizers::untangle(m, options);
        if (r.success() && optimizers::count_tangled(m) == 0) ++untangled;
      }
      ASSERT_GE(tangled, 90);
      EXPECT_GE(untangled, c.min_rate * tangled)
          << optimizers::to_string(c.method) << " on " << n << "^2 quads: " << untangled << " of " << tangled;
    }
  }
}

TEST(Untangle, FixedFlagsAreHonoured) {
  mesh::HexMesh m = tangled_box(6, 0.9, 42);
  m.fixed.assign(m.num_points(), 0);
  // Pin every third interior node where the perturbation put it.
  const auto topology = mesh::build_topology(m);
  int pinned = 0;
  for (int v = 0; v < m.num_points(); ++v)
    if (!topology.boundary_node[v] && v % 3 == 0) {
      m.fixed[v] = 1;
      ++pinned;
    }
  ASSERT_GT(pinned, 20);
  const mesh::HexMesh original = m;
  const auto r = optimizers::untangle(m);
  // Whether or not it untangles with these nodes pinned, they must stay.
  for (int v = 0; v < m.num_points(); ++v)
    if (original.fixed[v] || topology.boundary_node[v]) {
      ASSERT_TRUE(m.points.col(v) == original.points.col(v));
    }
  EXPECT_EQ(r.free_nodes, static_cast<int>(mesh::free_nodes(original, topology).nodes.size()));
}

TEST(Untangle, AlreadyUntangledMeshIsLeftAlone) {
  mesh::HexMesh m = mesh::structured_box(3, 3, 3);
  const mesh::HexMesh original = m;
  const auto r = optimizers::untangle(m);
  EXPECT_EQ(outcome(r), "already-untangled");
  EXPECT_TRUE(r.success());
  EXPECT_TRUE(m.points == original.points);
}

TEST(Untangle, InvertedBoundaryIsReportedImpossibleAtOnce) {
  mesh::HexMesh m = mirrored_boundary_box();
  const mesh::HexMesh original = m;
  const auto r = optimizers::untangle(m);
  EXPECT_EQ(outcome(r), "impossible");
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.summary.iterations, 0);
  EXPECT_EQ(r.stuck_cells, 8);
  EXPECT_NE(r.summary.reason.find("no free node"), std::string::npos) << r.summary.reason;
  EXPECT_TRUE(m.points == original.points);
}

TEST(Untangle, CrossedBoundaryStallsInsteadOfLooping) {
  for (auto method : {UntangleMethod::kAuto, UntangleMethod::kKnupp, UntangleMethod::kRegularized}) {
    mesh::QuadMesh m = crossed_boundary_quads();
    const mesh::QuadMesh original = m;
    UntangleOptions options;
    options.method = method;
    const auto start = std::chrono::steady_clock::now();
    const auto r = optimizers::untangle(m, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    SCOPED_TRACE(optimizers::to_string(method));
    EXPECT_EQ(outcome(r), "stalled") << r.summary.reason;
    EXPECT_FALSE(r.success());
    EXPECT_GT(r.after.tangled_cells, 0);
    EXPECT_LE(r.after.tangled_cells, r.before.tangled_cells);
    EXPECT_LT(r.summary.iterations, options.max_iterations) << "gave up by the stall test, not the iteration cap";
    EXPECT_LT(seconds, 10.0);
    for (int v : pinned_nodes(original)) EXPECT_TRUE(m.points.col(v) == original.points.col(v));
  }
}

TEST(Untangle, StopsWhenInterrupted) {
  mesh::HexMesh m = tangled_box(8, 1.0, 7);
  std::atomic<bool> flag{true};
  UntangleOptions options;
  options.interrupt = &flag;
  const auto r = optimizers::untangle(m, options);
  EXPECT_EQ(r.summary.status, Status::kInterrupted);
  EXPECT_LE(r.summary.iterations, 1);
}

TEST(Untangle, IterationLimitIsRespected) {
  mesh::HexMesh m = tangled_box(8, 3.0, 7);
  UntangleOptions options;
  options.method = UntangleMethod::kKnupp;
  options.max_iterations = 3;
  const auto r = optimizers::untangle(m, options);
  EXPECT_EQ(r.summary.status, Status::kIterationLimit);
  EXPECT_LE(r.summary.iterations, 3);
  EXPECT_LE(r.after.tangled_cells, r.before.tangled_cells);  // the best iterate is kept
}

TEST(Untangle, SettingsAreChecked) {
  mesh::HexMesh m = tangled_box(3, 0.9, 1);
  UntangleOptions options;
  options.method = UntangleMethod::kKnupp;
  options.settings = {{"beta", 0.05}, {"exponent", 1.0}};
  EXPECT_TRUE(optimizers::untangle(m, options).success());
  options.settings = {{"betta", 0.05}};
  m = tangled_box(3, 0.9, 1);
  EXPECT_THROW(optimizers::untangle(m, options), InputError);
  options.method = UntangleMethod::kAuto;
  options.settings = {{"epsilon", 0.02}, {"beta", 0.2}, {"knupp", {{"retries", 1}}}};
  m = tangled_box(3, 0.9, 1);
  EXPECT_TRUE(optimizers::untangle(m, options).success());
  options.settings = {{"nonsense", 1}};
  EXPECT_THROW(optimizers::untangle(m, options), InputError);
  EXPECT_THROW(optimizers::parse_untangle_method("laplace"), InputError);
}

TEST(Untangle, ResultJson) {
  mesh::HexMesh m = read_shared<8>("mesquite/hex_5_tangled.vtk");
  const auto j = optimizers::to_json(optimizers::untangle(m));
  EXPECT_EQ(j["status"], "untangled");
  EXPECT_EQ(j["success"], true);
  EXPECT_EQ(j["tangled"]["before"], 36);
  EXPECT_EQ(j["tangled"]["after"], 0);
  EXPECT_FALSE(j["stages"].empty());
}

// The stage reports the shape stages' Summary: its optimizer name, status, counts and the
// tangled cells before and after; each method run is a Summary of its own, and their iterations
// and evaluations add up to the stage's.
TEST(Untangle, StageSummaryIsTheCommonSummary) {
  for (auto method : {UntangleMethod::kKnupp, UntangleMethod::kRegularized, UntangleMethod::kAuto}) {
    mesh::HexMesh m = read_shared<8>("mesquite/hex_5_tangled.vtk");
    UntangleOptions options;
    options.method = method;
    const auto r = optimizers::untangle(m, options);
    SCOPED_TRACE(optimizers::to_string(method));
    EXPECT_EQ(r.summary.status, Status::kConverged);
    EXPECT_EQ(r.summary.optimizer, "untangle-" + r.method);
    EXPECT_EQ(r.summary.initial.tangled, 36);
    EXPECT_EQ(r.summary.final.tangled, 0);
    ASSERT_FALSE(r.stages.empty());
    int iterations = 0;
    long evaluations = 0;
    for (const auto& stage : r.stages) {
      iterations += stage.iterations;
      evaluations += stage.evaluations;
    }
    EXPECT_EQ(iterations, r.summary.iterations);
    EXPECT_EQ(evaluations, r.summary.evaluations);
    EXPECT_GT(r.summary.iterations, 0);
    EXPECT_EQ(r.stages.back().final.tangled, 0);
    EXPECT_EQ(r.stages.back().optimizer, r.method);
  }
  // Impossible and stalled are failures, told apart by the stuck cells.
  mesh::HexMesh mirrored = mirrored_boundary_box();
  const auto impossible = optimizers::untangle(mirrored);
  EXPECT_EQ(impossible.summary.status, Status::kFailed);
  EXPECT_GT(impossible.stuck_cells, 0);
  mesh::QuadMesh crossed = crossed_boundary_quads();
  const auto stalled = optimizers::untangle(crossed);
  EXPECT_EQ(stalled.summary.status, Status::kFailed);
  EXPECT_EQ(stalled.stuck_cells, 0);
  EXPECT_EQ(outcome(stalled), "stalled");
}

TEST(UntangleOptimize, TangledInputIsUntangledThenImproved) {
  mesh::HexMesh m = read_shared<8>("mesquite/hex_5_tangled.vtk");
  optimizers::OptimizeRequest request;
  const auto r = optimizers::optimize(m, request);
  ASSERT_TRUE(r.untangle.has_value());
  EXPECT_TRUE(r.untangle->success());
  EXPECT_FALSE(r.untangle_failed());
  EXPECT_EQ(r.before.tangled, 36);
  EXPECT_EQ(r.after.tangled, 0);
  EXPECT_EQ(r.summary.optimizer, "paper-cg");
  EXPECT_LT(r.after.condition.max, request.problem.p);
  const auto j = optimizers::to_json(r);
  EXPECT_EQ(j["untangle"]["status"], "untangled");
  EXPECT_EQ(j["interrupted"], false);
}

TEST(UntangleOptimize, NeverRefusesATangledInput) {
  mesh::HexMesh m = read_shared<8>("mesquite/hex_5_tangled.vtk");
  optimizers::OptimizeRequest request;
  request.untangle = optimizers::UntangleMode::kNever;
  EXPECT_THROW(optimizers::optimize(m, request), InputError);
}

TEST(UntangleOptimize, UntangledInputSkipsTheStageUnlessAlways) {
  mesh::HexMesh m = mesh::structured_box(4, 4, 4);
  mesh::PerturbOptions perturb;
  perturb.amplitude = 0.3;
  mesh::perturb_free_nodes(m, perturb);
  optimizers::OptimizeRequest request;
  mesh::HexMesh copy = m;
  EXPECT_FALSE(optimizers::optimize(copy, request).untangle.has_value());
  request.untangle = optimizers::UntangleMode::kAlways;
  copy = m;
  const auto r = optimizers::optimize(copy, request);
  ASSERT_TRUE(r.untangle.has_value());
  EXPECT_EQ(outcome(*r.untangle), "already-untangled");
}

TEST(UntangleOptimize, FailureKeepsTheBestMeshAndSkipsTheShapeStage) {
  mesh::QuadMesh m = crossed_boundary_quads();
  optimizers::OptimizeRequest request;
  const auto r = optimizers::optimize(m, request);
  EXPECT_TRUE(r.untangle_failed());
  EXPECT_EQ(r.summary.status, optimizers::Status::kFailed);
  EXPECT_NE(r.summary.reason.find("could not untangle"), std::string::npos);
}

TEST(UntangleOptimize, UntangleOptimizerNamesRunOnlyTheStage) {
  for (const std::string name : {"untangle", "untangle-knupp", "untangle-regularized"}) {
    ASSERT_TRUE(optimizers::has_optimizer(name));
    mesh::HexMesh m = read_shared<8>("mesquite/hex_5_tangled.vtk");
    optimizers::OptimizeRequest request;
    request.optimizer = name;
    const auto r = optimizers::optimize(m, request);
    ASSERT_TRUE(r.untangle.has_value());
    EXPECT_TRUE(r.untangle->success()) << name;
    EXPECT_EQ(r.after.tangled, 0);
    EXPECT_EQ(r.summary.optimizer.rfind("untangle", 0), 0u);
    if (name == "untangle-knupp") {
      EXPECT_EQ(r.untangle->method, "knupp");
    } else if (name == "untangle-regularized") {
      EXPECT_EQ(r.untangle->method, "regularized");
    }
  }
}

}  // namespace
}  // namespace hexshape::testing
