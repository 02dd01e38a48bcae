// `hexshape run` and `hexshape gallery` write only inside their output folder: a name that is a
// path (relative with "..", or absolute) is refused with one line before anything is written.
#include "tests/support/test_support.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

// Enough ".." to climb from any working folder to the root, then down to `target`: what
// results/<name> would have resolved to before names were checked.
std::string escaping_name(const std::filesystem::path& target) {
  std::string name;
  for (int i = 0; i < 64; ++i) name += "../";
  return name + target.relative_path().string();
}

TEST(RunNames, AnEscapingNameIsRefusedAndNothingIsWritten) {
  ScratchDir dir;
  const auto escaped = dir / "escaped";
  for (const std::string& name : {escaping_name(escaped), escaped.string()}) {
    nlohmann::json spec = {{"name", name},
                           {"mesh", {{"generator", "box"}, {"cells", 2}}},
                           {"stop", {{"max_iterations", 1}}}};
    write_text(dir / "spec.json", spec.dump());
    // Without --out the default folder is results/<name>; with --out the name still must be plain.
    for (const bool with_out : {false, true}) {
      std::vector<std::string> args = {"run", (dir / "spec.json").string(), "--quiet"};
      if (with_out) args.insert(args.end(), {"--out", (dir / "out").string()});
      const RunResult r = run_hexshape(args);
      EXPECT_EQ(r.exit_code, 1) << r.err;
      EXPECT_EQ(lines_in(r.err), 1) << r.err;
      EXPECT_EQ(r.err.rfind("hexshape: error: name: expected a plain name, not a path", 0), 0u) << r.err;
      EXPECT_FALSE(std::filesystem::exists(escaped)) << name;
      EXPECT_FALSE(std::filesystem::exists(dir / "out"));
    }
  }
}

TEST(RunNames, AStudysEscapingNameIsRefusedToo) {
  ScratchDir dir;
  const nlohmann::json spec = {{"type", "level-set"}, {"configuration", "fig2"}, {"grid", 3},
                               {"name", escaping_name(dir / "escaped")}};
  write_text(dir / "spec.json", spec.dump());
  for (const char* command : {"run", "levelset"}) {
    const RunResult r = run_hexshape({command, (dir / "spec.json").string(), "--out", (dir / "out").string(), "--quiet"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(lines_in(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("name: expected a plain name, not a path"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "escaped.json"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  }
}

TEST(RunNames, TheGallerysStemMustBePlain) {
  ScratchDir dir;
  for (const std::string& name : {std::string("../escaped"), (dir / "escaped").string(), std::string(".."),
                                  std::string("")}) {
    const RunResult r = run_hexshape({"gallery", "--out", (dir / "out").string(), "--name", name, "--quiet"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(lines_in(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("hexshape: --name: expected", 0), 0u) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "escaped.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace hexshape::testing
