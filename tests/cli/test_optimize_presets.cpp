// hexshape optimize's configurations come from the presets table: no option is --preset fast,
// --paper is --preset paper, and every option given overrides what the preset sets.
#include "tests/support/test_support.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using Json = nlohmann::json;

class OptimizePresets : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult r = run_hexshape({"generate", input().string(), "--cells", "4", "--perturb", "0.3", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  std::filesystem::path input() const { return scratch_ / "in.vtk"; }

  // The --json summary of a run with these options, without its timings.
  Json run(std::vector<std::string> options) {
    std::vector<std::string> args = {"optimize", input().string(), (scratch_ / "out.vtk").string(), "--json",
                                     "--threads", "1", "--max-iterations", "5"};
    args.insert(args.end(), options.begin(), options.end());
    const RunResult r = run_hexshape(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    Json j = Json::parse(r.out);
    strip_timings(j);
    return j;
  }

  // Removes every key ending in "seconds", at any depth.
  static void strip_timings(Json& j) {
    if (j.is_array())
      for (auto& e : j) strip_timings(e);
    if (!j.is_object()) return;
    for (auto it = j.begin(); it != j.end();) {
      const std::string& key = it.key();
      if (key.size() >= 7 && key.compare(key.size() - 7, 7, "seconds") == 0) {
        it = j.erase(it);
      } else {
        strip_timings(*it);
        ++it;
      }
    }
  }

  ScratchDir scratch_;
};

TEST_F(OptimizePresets, NoOptionIsFastAndPaperIsThePaperPreset) {
  const Json plain = run({}), fast = run({"--preset", "fast"}), paper = run({"--paper"}),
             preset_paper = run({"--preset", "paper"});
  EXPECT_EQ(plain, fast);
  EXPECT_EQ(paper, preset_paper);
  EXPECT_EQ(fast["optimizer"], "worst-cg");
  EXPECT_EQ(paper["optimizer"], "paper-cg");
  // fast optimizes over all 64 cells (no culling); paper culls.
  EXPECT_EQ(fast["active_cells"], 64);
  EXPECT_LT(paper["active_cells"].get<int>(), 64);
}

TEST_F(OptimizePresets, OptionsOverrideThePreset) {
  // The paper preset with culling off, floor 0 and worst-cg is the fast preset without its
  // do-no-harm, its scaled-Jacobian polish and its budget past p; with the budget, the same.
  EXPECT_EQ(run({"--paper", "--no-cull", "--floor", "0", "--optimizer", "worst-cg"}),
            run({"--allow-worse", "--no-sj-polish", "--target-budget", "0"}));
  EXPECT_EQ(run({"--paper", "--no-cull", "--floor", "0", "--optimizer", "worst-cg", "--target-budget", "250000"}),
            run({"--allow-worse", "--no-sj-polish"}));
  EXPECT_EQ(run({"--cull"})["active_cells"], run({"--paper"})["active_cells"]);
  EXPECT_EQ(run({"--optimizer", "lbfgs"})["optimizer"], "lbfgs");
}

TEST_F(OptimizePresets, UnknownOrContradictoryPresetsAreUsageErrors) {
  const RunResult unknown = run_hexshape({"optimize", input().string(), (scratch_ / "o.vtk").string(), "--preset", "slow"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_EQ(unknown.err, "hexshape: --preset: unknown preset 'slow' (known: fast, paper)\n");
  const RunResult both =
      run_hexshape({"optimize", input().string(), (scratch_ / "o.vtk").string(), "--paper", "--preset", "fast"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_EQ(both.err, "hexshape: optimize: --paper and --preset fast contradict each other\n");
  EXPECT_FALSE(std::filesystem::exists(scratch_ / "o.vtk"));
}

}  // namespace
}  // namespace hexshape::testing
