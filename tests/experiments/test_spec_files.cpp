// Every experiments/*.json in the source tree is a valid spec that `hexshape run` accepts, named
// after its file and described.
#include "experiments/spec.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using experiments::Json;

TEST(SpecFiles, EveryExperimentFileValidates) {
  const std::filesystem::path dir = std::filesystem::path(HEXSHAPE_SOURCE_DIR) / "experiments";
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    try {
      const experiments::ExperimentSpec spec = experiments::load_experiment(entry.path());
      EXPECT_EQ(spec.name, entry.path().stem().string()) << "the name should match the file";
      EXPECT_FALSE(spec.description.empty()) << entry.path();
      ++checked;
    } catch (const InputError& e) {
      ADD_FAILURE() << entry.path() << ": " << e.what();
    }
  }
  EXPECT_GE(checked, 8);
}

// The files name no preset, so they run with the default one; adding "preset": "paper" to each
// changes none of its runs' requests (the same optimizer, floor, culling and gradient as before
// presets existed).
TEST(SpecFiles, EveryFileRunsWithThePaperPresetItsRunsHadBefore) {
  const std::filesystem::path dir = std::filesystem::path(HEXSHAPE_SOURCE_DIR) / "experiments";
  int compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    const experiments::ExperimentSpec as_written = experiments::load_experiment(entry.path());
    if (as_written.type != "optimize") continue;
    EXPECT_FALSE(as_written.raw.contains("preset")) << entry.path() << ": update this test's premise";
    Json with_paper = as_written.raw;
    with_paper["preset"] = "paper";
    const experiments::ExperimentSpec explicit_paper = experiments::parse_experiment(with_paper, dir, as_written.name);
    ASSERT_EQ(as_written.runs.size(), explicit_paper.runs.size()) << entry.path();
    for (std::size_t i = 0; i < as_written.runs.size(); ++i) {
      const auto& a = as_written.runs[i].request;
      const auto& b = explicit_paper.runs[i].request;
      EXPECT_EQ(a.optimizer, b.optimizer) << entry.path() << " run " << i;
      EXPECT_EQ(a.problem.floor, b.problem.floor) << entry.path() << " run " << i;
      EXPECT_EQ(a.problem.cull, b.problem.cull) << entry.path() << " run " << i;
      EXPECT_EQ(a.problem.gradient, b.problem.gradient) << entry.path() << " run " << i;
      EXPECT_EQ(a.options.settings, b.options.settings) << entry.path() << " run " << i;
      ++compared;
    }
  }
  EXPECT_GE(compared, 20);
}

}  // namespace
}  // namespace hexshape::testing
