// No registered optimizer but those whose registry entry declares may_tangle (laplace) ever
// accepts a tangled iterate (paper, Section 6: "no tangled elements are created"): every iterate
// an optimizer records (OptimizerOptions::on_iterate) is checked, on seeded random perturbed hex and quad meshes up to amplitude 0.45 and on every
// untangled mesh in ../shared/meshes.
//
// Planar quad meshes are also checked against the plane's fixed normal, which catches quads
// flipped as a whole (a quad whose free nodes jump across the hole of
// mesquite/quads/hole_scheme.vtk has the same shape as its mirror image); the Problem measures
// each quad against its starting normal, so no optimizer may accept such an iterate.
#include "tests/optimizers/optimizer_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

// Every registered optimizer but those whose entry says they may tangle (laplace), with these
// members of the NLopt family: gradient methods everywhere, derivative-free ones on small
// problems only (they refuse more than 300 variables).
const std::map<std::string, std::vector<std::string>> kGradientMembers = {
    {"nlopt:",
     {"nlopt:LD_LBFGS", "nlopt:LD_MMA", "nlopt:LD_CCSAQ", "nlopt:LD_TNEWTON_PRECOND_RESTART", "nlopt:LD_VAR2"}}};
const std::map<std::string, std::vector<std::string>> kSmallProblemMembers = {
    {"nlopt:", {"nlopt:LN_SBPLX", "nlopt:LN_NELDERMEAD", "nlopt:LN_BOBYQA"}}};
// For the largest meshes, to keep the test short: one member of the family.
const std::map<std::string, std::vector<std::string>> kLargeMeshMembers = {{"nlopt:", {"nlopt:LD_LBFGS"}}};

bool never_tangles(const optimizers::OptimizerInfo& info) { return !info.may_tangle; }

enum class Set { kLarge, kGradient, kAll };

struct Watch {
  int records = 0;
  int tangled = 0;  // records with a tangled element (Problem::quality)
  int flipped = 0;  // records with a corner flipped against the plane's normal (planar quads)
};

// Runs `optimizer` and checks every recorded iterate; returns the summary.
template <int K>
optimizers::Summary run_watched(const mesh::CellMesh<K>& m, const std::string& optimizer,
                                const optimizers::ProblemOptions& problem_options,
                                optimizers::OptimizerOptions options, Watch& watch) {
  auto problem = optimizers::make_problem(m, "condition", problem_options);
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  if constexpr (K == 4) normal = plane_normal(m);
  options.on_iterate = [&](const double* x) {
    ++watch.records;
    if (problem->quality(x).tangled > 0) ++watch.tangled;
    if constexpr (K == 4)
      if (normal.norm() > 0 && flipped_corners(problem->points_at(x), m, normal) > 0) ++watch.flipped;
  };
  Eigen::VectorXd x = problem->initial_point();
  optimizers::Summary s = optimizers::make_optimizer(optimizer)->minimize(*problem, x, options);
  if (problem->quality(x.data()).tangled > 0) ++watch.tangled;
  if constexpr (K == 4)
    if (normal.norm() > 0 && flipped_corners(problem->points_at(x.data()), m, normal) > 0) ++watch.flipped;
  return s;
}

// Cases where a planar quad mesh ended up with quads flipped against the plane normal.
std::vector<std::string> g_flipped;

void report_flipped_quads() {
  if (g_flipped.empty()) return;
  std::string list;
  for (const auto& f : g_flipped) list += "\n  " + f;
  g_flipped.clear();
  ADD_FAILURE() << "these runs accepted quads flipped as a whole against the mesh plane:" << list;
}

template <int K>
void expect_never_tangles(const mesh::CellMesh<K>& m, const std::string& what, int max_iterations, Set set) {
  for (bool paper_setting : {true, false}) {
    optimizers::ProblemOptions o;
    o.threads = 1;
    if (!paper_setting) {  // everything moves, and further
      o.cull = false;
      o.floor = 0.0;
    }
    optimizers::OptimizerOptions options;
    options.max_iterations = max_iterations;
    options.stop_at_target = paper_setting;
    std::vector<std::string> optimizers =
        registered_optimizers(never_tangles, set == Set::kLarge ? kLargeMeshMembers : kGradientMembers);
    if (set == Set::kAll)
      for (const auto& [family, members] : kSmallProblemMembers)
        optimizers.insert(optimizers.end(), members.begin(), members.end());
    for (const auto& optimizer : optimizers) {
      Watch watch;
      const optimizers::Summary s = run_watched(m, optimizer, o, options, watch);
      const std::string label = what + (paper_setting ? " (p 2, culled)" : " (no floor, no culling)") + " with " +
                                optimizer + ": " + optimizers::to_string(s.status) + ", " + s.reason;
      EXPECT_GT(watch.records, 0) << label;
      EXPECT_EQ(watch.tangled, 0) << label;
      if (watch.flipped > 0) g_flipped.push_back(label + " (" + std::to_string(watch.flipped) + " iterates)");
      EXPECT_EQ(s.final.tangled, 0) << label;
      EXPECT_NE(s.status, optimizers::Status::kTangled) << label;
      if (optimizers::optimizer_entry(optimizer).value.minimizes_objective)
        EXPECT_LE(s.final_objective, s.initial_objective) << label;
    }
  }
}

TEST(NeverTangles, RandomPerturbedHexBoxes) {
  for (double amplitude : {0.25, 0.35, 0.45})
    for (std::uint64_t seed : {1, 2}) {
      const mesh::HexMesh m = perturbed_box(4, amplitude, seed);
      expect_never_tangles(m, "hex box amplitude " + std::to_string(amplitude) + " seed " + std::to_string(seed), 60,
                           Set::kAll);
    }
}

TEST(NeverTangles, RandomPerturbedQuadRectangles) {
  for (double amplitude : {0.25, 0.35, 0.45})
    for (std::uint64_t seed : {1, 2, 3}) {
      const mesh::QuadMesh m = perturbed_rectangle(7, amplitude, seed);
      expect_never_tangles(m, "quad rectangle amplitude " + std::to_string(amplitude) + " seed " + std::to_string(seed),
                           60, Set::kAll);
    }
  report_flipped_quads();
}

TEST(NeverTangles, BentChannelWhereLaplaceTangles) {
  expect_never_tangles(bent_channel(6, 10), "bent L channel", 100, Set::kGradient);
  report_flipped_quads();
}

TEST(NeverTangles, SharedMeshes) {
  int checked = 0;
  for (const auto& path : shared_meshes()) {
    mesh::MeshFile file = mesh::read_mesh_file(path);
    const std::string name = path.filename().string();
    if (!file.hexes.empty()) {
      const mesh::HexMesh m = mesh::take_hex_mesh(std::move(file));
      if (metrics::summarize(m).tangled > 0) continue;  // untangling is another tool's job
      expect_never_tangles(m, name, 10, m.num_cells() > 3000 ? Set::kLarge : Set::kGradient);
    } else {
      const mesh::QuadMesh m = mesh::take_quad_mesh(std::move(file));
      if (metrics::summarize(m).tangled > 0) continue;
      expect_never_tangles(m, name, 30, 3 * mesh::count_used_nodes(m) <= 300 ? Set::kAll : Set::kGradient);
    }
    ++checked;
  }
  EXPECT_GE(checked, 10);
  report_flipped_quads();
}

}  // namespace
}  // namespace hexshape::testing
