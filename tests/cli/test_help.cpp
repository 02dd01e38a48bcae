// The help texts list what the registries hold, so they cannot go stale: every metric,
// optimizer, preset and experiment type registered in the library appears, with its
// description, in `hexshape --help` and in the help of each command that takes it.
#include "experiments/experiment_types.hpp"
#include "mesh/mesh_file.hpp"
#include "metrics/registry.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

struct Listed {
  std::string kind, name, description;
};

std::string shown(const std::string& name) { return name.back() == ':' ? name + "<ALGORITHM>" : name; }

template <class Entries>
std::vector<Listed> listed(const std::string& kind, const Entries& entries) {
  std::vector<Listed> out;
  for (const auto& e : entries) out.push_back({kind, shown(e.name), e.description});
  return out;
}

std::vector<Listed> metrics() { return listed("metric", metrics::metric_entries()); }
std::vector<Listed> optimizers() { return listed("optimizer", optimizers::optimizer_entries()); }
std::vector<Listed> presets() { return listed("preset", optimizers::presets().entries()); }
std::vector<Listed> types() { return listed("experiment type", experiments::experiment_types().entries()); }

std::string help_of(const std::vector<std::string>& args) {
  const RunResult r = run_hexshape(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

// A row "  <name>  <description>" in one of the help's tables (a name may also head a row of
// another table, e.g. the command optimize and the experiment type optimize).
void expect_rows(const std::string& help, const std::vector<Listed>& entries, const std::string& where) {
  EXPECT_FALSE(entries.empty());
  for (const auto& e : entries) {
    bool found = false;
    for (auto at = help.find("\n  " + e.name + "  "); at != std::string::npos && !found;
         at = help.find("\n  " + e.name + "  ", at + 1)) {
      const std::string row = help.substr(at + 1, help.find('\n', at + 1) - at - 1);
      found = row.find(e.description) != std::string::npos;
    }
    EXPECT_TRUE(found) << where << " does not list the " << e.kind << " " << e.name << " with its description:\n"
                       << help;
  }
}

TEST(Help, TheTopLevelHelpListsEveryRegisteredName) {
  const std::string help = help_of({"--help"});
  for (const auto& list : {metrics(), optimizers(), presets(), types()}) expect_rows(help, list, "hexshape --help");
  // The family of NLopt algorithms is listed by its pattern, not as a bare "nlopt:".
  EXPECT_EQ(help.find("\n  nlopt:  "), std::string::npos);
}

TEST(Help, EachCommandListsWhatItTakes) {
  const std::string optimize = help_of({"optimize", "--help"});
  for (const auto& list : {metrics(), optimizers(), presets()}) expect_rows(optimize, list, "optimize --help");
  const std::string run = help_of({"run", "--help"});
  for (const auto& list : {types(), presets(), metrics(), optimizers()}) expect_rows(run, list, "run --help");
  // levelset runs every type but optimize.
  std::vector<Listed> studies = types();
  std::erase_if(studies, [](const Listed& e) { return e.name == "optimize"; });
  const std::string levelset = help_of({"levelset", "--help"});
  expect_rows(levelset, studies, "levelset --help");
  EXPECT_EQ(levelset.find("\n  optimize  "), std::string::npos);
}

TEST(Help, EveryMeshCommandListsTheFileFormats) {
  const std::string top = help_of({"--help"});
  const auto from = top.find("\nfile formats (");
  ASSERT_NE(from, std::string::npos);
  const std::string formats = top.substr(from, top.find("\n\n", from) - from);
  const std::string table = formats.substr(formats.find('\n', 1));  // the rows
  for (const auto& e : mesh::mesh_formats().entries())
    for (const auto& extension : e.value.extensions)
      EXPECT_NE(table.find(extension), std::string::npos) << extension << " missing from\n" << formats;
  for (const char* command : {"optimize", "quality", "convert", "generate", "surface", "partition"})
    EXPECT_NE(help_of({command, "--help"}).find(table), std::string::npos) << command << " --help lacks the formats";
}

}  // namespace
}  // namespace hexshape::testing
