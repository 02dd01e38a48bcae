// Every experiments/*.json in the source tree is a valid spec that `hexshape run` accepts, named
// after its file and described.
#include "experiments/spec.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>


namespace hexshape::testing {
namespace {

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

}  // namespace
}  // namespace hexshape::testing
