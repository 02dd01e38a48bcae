// AtomicFile: the target appears only on commit, complete; nothing is left behind on failure.
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

std::vector<std::string> entries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFile, WritesOnCommitOnly) {
  ScratchDir dir;
  const auto target = dir / "out.vtk";
  {
    mesh::AtomicFile file(target);
    file.stream() << "hello\n";
    EXPECT_FALSE(std::filesystem::exists(target));
    EXPECT_TRUE(std::filesystem::exists(file.temporary()));
    EXPECT_EQ(file.temporary().parent_path(), target.parent_path());
    EXPECT_EQ(file.temporary().extension(), ".vtk");
    file.commit();
  }
  EXPECT_EQ(read_text(target), "hello\n");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"out.vtk"});
}

TEST(AtomicFile, AbandonedWriteLeavesNothing) {
  ScratchDir dir;
  write_text(dir / "keep.vtk", "old");
  {
    mesh::AtomicFile file(dir / "keep.vtk");
    file.stream() << "new, never committed";
  }
  {
    mesh::AtomicFile file(dir / "fresh.vtk");
    file.stream() << "never committed";
  }
  EXPECT_EQ(read_text(dir / "keep.vtk"), "old");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"keep.vtk"});
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  ScratchDir dir;
  write_text(dir / "a.txt", "old content that is longer");
  mesh::write_file_atomically(dir / "a.txt", std::string("new\0binary", 10));
  EXPECT_EQ(read_text(dir / "a.txt"), std::string("new\0binary", 10));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"a.txt"});
}

TEST(AtomicFile, MissingFolderIsAnInputErrorNamingTheTarget) {
  ScratchDir dir;
  const auto target = dir / "no" / "such" / "folder.vtk";
  try {
    mesh::AtomicFile file(target);
    FAIL() << "opened a file in a missing folder";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

TEST(AtomicFile, RenameOntoAFolderFailsAndCleansUp) {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "taken.vtk");
  write_text(dir / "taken.vtk" / "inside", "x");
  EXPECT_THROW(mesh::write_file_atomically(dir / "taken.vtk", "content"), InputError);
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"taken.vtk"});
  EXPECT_TRUE(std::filesystem::is_directory(dir / "taken.vtk"));
}

TEST(AtomicFile, TemporaryPathIsHiddenBesideTheTarget) {
  const std::filesystem::path t = mesh::AtomicFile::temporary_path("/some/dir/result.vtu");
  EXPECT_EQ(t.parent_path(), "/some/dir");
  EXPECT_EQ(t.extension(), ".vtu");
  EXPECT_EQ(t.filename().string().front(), '.');
  EXPECT_NE(t.filename(), "result.vtu");
  EXPECT_EQ(mesh::AtomicFile::temporary_path("bare.mesh").parent_path(), "");
}

}  // namespace
}  // namespace hexshape::testing
