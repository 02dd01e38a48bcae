// The CLI's error paths: a bad input is one line on stderr naming the file and a non-zero exit;
// a failed write leaves nothing behind; --help works everywhere; usage errors exit 2.
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

namespace hexshape::testing {
namespace {

std::vector<std::string> entries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

const std::string kTwoHexes =
    "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 double\n"
    "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n0 0 1\n1 0 1\n2 0 1\n0 1 1\n1 1 1\n2 1 1\n"
    "CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 5 4 7 8 11 10\nCELL_TYPES 2\n12\n12\n";

std::string with(const std::string& from, const std::string& to) {
  std::string text = kTwoHexes;
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("'" + from + "' not in the test mesh");
  return text.replace(at, from.size(), to);
}

TEST(CliErrors, QualityOnAValidFileWorks) {
  ScratchDir dir;
  write_text(dir / "ok.vtk", kTwoHexes);
  const RunResult r = run_hexshape({"quality", (dir / "ok.vtk").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("hexahedra"), std::string::npos) << r.out;
}

TEST(CliErrors, QualityOnBadFiles) {
  ScratchDir dir;
  struct Case {
    std::string name, content, what;
  };
  const std::vector<Case> cases = {
      {"garbage.vtk", "this is not a mesh\n", "not a legacy VTK file"},
      {"binary-garbage.vtk", std::string("\x00\xff\x13\x37 # vtk", 10), ""},
      {"empty.vtk", "", "empty file"},
      {"index.vtk", with("8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 12"), "out of range"},
      {"negative.vtk", with("8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 -1"), "out of range"},
      {"twice.vtk", with("8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 1"), "twice"},
      {"nan.vtk", with("1 0 0\n", "1 nan 0\n"), "finite"},
      {"counts.vtk", with("CELL_TYPES 2", "CELL_TYPES 3"), "does not match"},
      {"huge.vtk", with("POINTS 12", "POINTS 1000000000000"), "too many points"},
      {"truncated.vtk", kTwoHexes.substr(0, kTwoHexes.size() - 10), ""},
      {"tets.vtk",
       with("CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 5 4 7 8 11 10\nCELL_TYPES 2\n12\n12\n",
            "CELLS 2 10\n4 0 1 3 6\n4 1 2 4 7\nCELL_TYPES 2\n10\n10\n"),
       "no quadrilaterals"},
      {"bad.vtu", "<VTKFile type=\"UnstructuredGrid\"><Piece NumberOfPoints=\"x\"></VTKFile>", "NumberOfPoints"},
      {"bad.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 0 0\nHexahedra\n1\n1 1 1 1 1 1 1 1 0\n", "twice"},
      {"bad.obj", "v 0 0 0\nf 1 2 3 4\n", "out of range"},
      {"bad.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n", "PLY header"},
      {"bad.stl", "solid nothing\nendsolid\n", ""},
      {"mesh.xyz", "1 2 3\n", "unknown mesh format"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.name);
    const auto path = dir / c.name;
    write_text(path, c.content);
    // The error comes while loading, before the output format matters: --json on a few only.
    const RunResult r = i % 5 == 0 ? run_hexshape({"quality", path.string(), "--json"}) : run_hexshape({"quality", path.string()});
    expect_one_line_error(r, 1, path.string());
    EXPECT_NE(r.err.find(c.what), std::string::npos) << r.err;
  }
  expect_one_line_error(run_hexshape({"quality", (dir / "missing.vtk").string()}), 1, (dir / "missing.vtk").string());
  std::filesystem::create_directory(dir / "folder.vtk");
  expect_one_line_error(run_hexshape({"quality", (dir / "folder.vtk").string()}), 1, "directory");
}

TEST(CliErrors, ConvertFailuresLeaveNoFile) {
  ScratchDir dir;
  write_text(dir / "in.vtk", kTwoHexes);
  write_text(dir / "a-file", "x");
  std::filesystem::create_directory(dir / "out");
  std::filesystem::create_directory(dir / "out" / "taken.vtk");
  const std::vector<std::string> targets = {
      (dir / "out" / "result.xyz").string(),         // unknown extension
      (dir / "out" / "result").string(),             // no extension
      (dir / "out" / "result.obj").string(),         // hexes cannot be written as OBJ
      (dir / "out" / "missing" / "result.vtk").string(),  // no such folder
      (dir / "a-file" / "result.vtu").string(),      // a file where a folder should be
      (dir / "out" / "taken.vtk").string(),          // a folder where the file should go
  };
  for (const std::string& target : targets) {
    SCOPED_TRACE(target);
    expect_one_line_error(run_hexshape({"convert", (dir / "in.vtk").string(), target}), 1, target);
    EXPECT_EQ(entries(dir / "out"), std::vector<std::string>{"taken.vtk"});
    EXPECT_TRUE(std::filesystem::is_empty(dir / "out" / "taken.vtk"));
  }
  if (::geteuid() != 0) {  // root writes anywhere
    std::filesystem::create_directory(dir / "locked");
    ::chmod((dir / "locked").c_str(), 0500);
    const std::string target = (dir / "locked" / "result.vtk").string();
    expect_one_line_error(run_hexshape({"convert", (dir / "in.vtk").string(), target}), 1, target);
    EXPECT_TRUE(std::filesystem::is_empty(dir / "locked"));
    ::chmod((dir / "locked").c_str(), 0700);
  }
  // A bad input writes nothing either.
  write_text(dir / "bad.vtk", with("CELL_TYPES 2", "CELL_TYPES 3"));
  expect_one_line_error(run_hexshape({"convert", (dir / "bad.vtk").string(), (dir / "out" / "x.vtk").string()}), 1, "bad.vtk");
  EXPECT_EQ(entries(dir / "out"), std::vector<std::string>{"taken.vtk"});
  // And a good conversion writes exactly the target.
  const RunResult ok = run_hexshape({"convert", (dir / "in.vtk").string(), (dir / "out" / "good.vtu").string(), "--quiet"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(entries(dir / "out"), (std::vector<std::string>{"good.vtu", "taken.vtk"}));
}

TEST(CliErrors, SurfaceOfAQuadMeshFails) {
  ScratchDir dir;
  mesh::write_mesh(dir / "quads.vtk", mesh::structured_rectangle(2, 2));
  expect_one_line_error(run_hexshape({"surface", (dir / "quads.vtk").string(), (dir / "s.obj").string()}), 1, "no hexahedra");
  EXPECT_FALSE(std::filesystem::exists(dir / "s.obj"));
}

TEST(CliErrors, QualityReferenceNeedsHexMeshes) {
  ScratchDir dir;
  write_text(dir / "ok.vtk", kTwoHexes);
  mesh::write_mesh(dir / "quads.vtk", mesh::structured_rectangle(2, 2));
  const std::string hexes = (dir / "ok.vtk").string(), quads = (dir / "quads.vtk").string();
  expect_one_line_error(run_hexshape({"quality", quads, "--reference", hexes}), 1, "no hexahedra");
  expect_one_line_error(run_hexshape({"quality", hexes, "--reference", quads}), 1, quads);
  expect_one_line_error(run_hexshape({"quality", hexes, "--reference", (dir / "missing.vtk").string()}), 1, "missing.vtk");
  expect_one_line_error(run_hexshape({"quality", hexes, "--reference"}), 2, "--reference");
  const RunResult same = run_hexshape({"quality", hexes, "--reference", hexes, "--json"});
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_NE(same.out.find("\"deviation\""), std::string::npos) << same.out;
  EXPECT_NE(same.out.find("\"max\": 0.0"), std::string::npos) << same.out;
}

TEST(CliErrors, HelpEverywhere) {
  const RunResult top = run_hexshape({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_EQ(top.err, "");
  // Each command with an option its help must describe.
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"quality", "--json"}, {"generate", "--perturb"}, {"convert", "--ascii"}, {"surface", "--quiet"}};
  for (const auto& [c, option] : commands) {
    SCOPED_TRACE(c);
    EXPECT_NE(top.out.find("  " + c + " "), std::string::npos) << top.out;
    const RunResult r = run_hexshape({c, c == "quality" ? "-h" : "--help"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out.rfind("usage: hexshape " + c, 0), 0u) << r.out;
    EXPECT_NE(r.out.find("options:"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("  --help"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("  " + option), std::string::npos) << r.out;
    EXPECT_GE(std::count(r.out.begin(), r.out.end(), '\n'), 8) << r.out;
  }
  EXPECT_EQ(run_hexshape({"help"}).exit_code, 0);
  EXPECT_EQ(run_hexshape({"--version"}).exit_code, 0);
}

TEST(CliErrors, UsageErrorsExitTwoWithOneLine) {
  ScratchDir dir;
  write_text(dir / "ok.vtk", kTwoHexes);
  const std::string ok = (dir / "ok.vtk").string();
  expect_one_line_error(run_hexshape({"frobnicate"}), 2, "unknown command 'frobnicate'");
  expect_one_line_error(run_hexshape({"--frobnicate"}), 2, "--frobnicate");
  expect_one_line_error(run_hexshape({"quality", ok, "--bogus"}), 2, "unknown option --bogus");
  expect_one_line_error(run_hexshape({"quality", ok, "--json=yes"}), 2, "--json");
  expect_one_line_error(run_hexshape({"quality", ok, "--kind"}), 2, "--kind");
  expect_one_line_error(run_hexshape({"quality", ok, "--kind", "tet"}), 2, "--kind");
  expect_one_line_error(run_hexshape({"quality"}), 2, "missing MESH");
  expect_one_line_error(run_hexshape({"quality", ok, ok}), 2, "unexpected argument");
  expect_one_line_error(run_hexshape({"convert", ok}), 2, "missing OUT");
  expect_one_line_error(run_hexshape({"convert", ok, (dir / "x.vtk").string(), "--binary"}), 2, "--binary");
  const std::string out = (dir / "g.vtk").string();
  expect_one_line_error(run_hexshape({"generate", out, "--cells", "x"}), 2, "--cells");
  expect_one_line_error(run_hexshape({"generate", out, "--cells", "0"}), 2, "--cells");
  expect_one_line_error(run_hexshape({"generate", out, "--cells", "2,2"}), 2, "--cells");
  expect_one_line_error(run_hexshape({"generate", out, "--perturb", "-1"}), 2, "--perturb");
  expect_one_line_error(run_hexshape({"generate", out, "--perturb", "nan"}), 2, "--perturb");
  expect_one_line_error(run_hexshape({"generate", out, "--seed", "12345678901234567890"}), 2, "--seed");
  expect_one_line_error(run_hexshape({"generate", out, "--lo", "1", "--hi", "0"}), 2, "--hi");
  expect_one_line_error(run_hexshape({"surface", ok}), 2, "missing OUT");
  const std::string o = (dir / "o.vtk").string();
  expect_one_line_error(run_hexshape({"optimize", ok, o, "--target-budget", "-1"}), 2, "--target-budget");
  expect_one_line_error(run_hexshape({"optimize", ok, o, "--target-budget", "2.5"}), 2, "--target-budget");
  expect_one_line_error(run_hexshape({"optimize", ok, o, "--target-budget", "x"}), 2, "--target-budget");
  EXPECT_TRUE(entries(dir.path()) == std::vector<std::string>{"ok.vtk"});
  // Without any arguments: the overview, and the usage exit code.
  const RunResult bare = run_hexshape({});
  EXPECT_EQ(bare.exit_code, 2);
  EXPECT_NE(bare.out.find("commands:"), std::string::npos);
}

}  // namespace
}  // namespace hexshape::testing
