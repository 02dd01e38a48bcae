// Every experiments/*.json in the source tree is a valid spec that `hexshape run` accepts. Files
// that name an optimizer this build does not have yet (laplace, smart-laplace, nlopt:...) are
// reported and skipped rather than failed.
#include "experiments/spec.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>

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
      const std::string m = e.what();
      const bool pending = m.find("unknown optimizer 'laplace'") != std::string::npos ||
                           m.find("unknown optimizer 'smart-laplace'") != std::string::npos ||
                           m.find("unknown optimizer 'nlopt:") != std::string::npos;
      if (pending) std::printf("skipped %s: %s (optimizer not in this build yet)\n", entry.path().filename().c_str(), m.c_str());
      else ADD_FAILURE() << entry.path() << ": " << m;
    }
  }
  EXPECT_GE(checked, 8);
}

}  // namespace
}  // namespace hexshape::testing
