// What hexshape sets when it starts itself again (cli/startup_environment.hpp): the wait policy
// and glibc's huge pages, each only when the user did not choose, and nothing once they are set
// (so the restarted process runs instead of restarting again).
#include "cli/startup_environment.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace hexshape::testing {
namespace {

using Set = std::vector<std::pair<std::string, std::string>>;

Set defaults_for(const std::map<std::string, std::string>& env) {
  return cli::startup_environment([&](const char* name) -> const char* {
    const auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  });
}

TEST(StartupEnvironment, SetsTheWaitPolicyAndHugePagesWhenNeitherWasChosen) {
  EXPECT_EQ(defaults_for({{"PATH", "/usr/bin"}}),
            (Set{{"OMP_WAIT_POLICY", "passive"}, {"GLIBC_TUNABLES", "glibc.malloc.hugetlb=1"}}));
}

TEST(StartupEnvironment, KeepsWhatTheUserChose) {
  EXPECT_EQ(defaults_for({{"OMP_WAIT_POLICY", "active"}}), (Set{{"GLIBC_TUNABLES", "glibc.malloc.hugetlb=1"}}));
  EXPECT_EQ(defaults_for({{"GOMP_SPINCOUNT", "1000"}}), (Set{{"GLIBC_TUNABLES", "glibc.malloc.hugetlb=1"}}));
  EXPECT_EQ(defaults_for({{"GLIBC_TUNABLES", "glibc.malloc.hugetlb=0"}}), (Set{{"OMP_WAIT_POLICY", "passive"}}));
}

TEST(StartupEnvironment, OnceSetNothingIsLeftToSetSoTheRestartedProcessRuns) {
  std::map<std::string, std::string> env;
  for (const auto& [name, value] : defaults_for(env)) env[name] = value;
  EXPECT_TRUE(defaults_for(env).empty());
}

}  // namespace
}  // namespace hexshape::testing
