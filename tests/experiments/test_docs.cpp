// experiments/README.md documents every experiment type and every preset that the registries
// hold, and every experiment file, so adding one without documenting it fails here.
#include "experiments/experiment_types.hpp"
#include "optimizers/presets.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

std::string readme() { return read_text(std::filesystem::path(HEXSHAPE_SOURCE_DIR) / "experiments" / "README.md"); }

TEST(ExperimentsReadme, MentionsEveryExperimentType) {
  const std::string text = readme();
  const auto names = experiments::experiment_types().names();
  EXPECT_GE(names.size(), 4u);
  for (const auto& name : names)
    EXPECT_NE(text.find("| `" + name + "` |"), std::string::npos)
        << "experiments/README.md has no row for the experiment type '" << name << "'";
}

TEST(ExperimentsReadme, MentionsEveryPreset) {
  const std::string text = readme();
  for (const auto& name : optimizers::presets().names())
    EXPECT_NE(text.find("| `" + name + "` |"), std::string::npos)
        << "experiments/README.md has no row for the preset '" << name << "'";
}

TEST(ExperimentsReadme, ListsEveryExperimentFile) {
  const std::string text = readme();
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(HEXSHAPE_SOURCE_DIR) / "experiments")) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on "`" + name + "`" here.
    std::string quoted(1, '`');
    quoted += entry.path().filename().string();
    quoted += '`';
    EXPECT_NE(text.find(quoted), std::string::npos)
        << "experiments/README.md does not list " << entry.path().filename();
  }
  EXPECT_GE(files, 8);
}

}  // namespace
}  // namespace hexshape::testing
