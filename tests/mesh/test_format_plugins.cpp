// The gmsh and Exodus formats are plugins (mesh/format_plugins.hpp): a process that reads other
// formats never maps libgmsh or libexoIIv2c; the first .msh or Exodus file loads only its own.
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace hexshape::testing {
namespace {

bool mapped(const std::string& library) {
  std::ifstream maps("/proc/self/maps");
  std::stringstream text;
  text << maps.rdbuf();
  return text.str().find(library) != std::string::npos;
}

TEST(FormatPlugins, EachLoadsOnlyWhenItsFormatIsUsed) {
  ScratchDir dir;
  const mesh::HexMesh box = mesh::structured_box(2, 2, 2);
  mesh::write_mesh(dir / "box.vtu", box);
  mesh::write_mesh(dir / "box.mesh", box);
  EXPECT_EQ(mesh::read_mesh_file(dir / "box.vtu").hexes.size(), 8u);
  EXPECT_EQ(mesh::read_mesh_file(dir / "box.mesh").hexes.size(), 8u);
  EXPECT_FALSE(mapped("libgmsh.so")) << "gmsh is loaded without a .msh file";
  EXPECT_FALSE(mapped("libexoIIv2c.so")) << "Exodus is loaded without an Exodus file";
  EXPECT_FALSE(mapped("libhexshape_gmsh.so"));

  mesh::write_mesh(dir / "box.msh", box);
  EXPECT_TRUE(mapped("libhexshape_gmsh.so"));
  EXPECT_TRUE(mapped("libgmsh.so"));
  EXPECT_FALSE(mapped("libexoIIv2c.so")) << "gmsh's plugin brought Exodus";
  const mesh::MeshFile msh = mesh::read_mesh_file(dir / "box.msh");
  EXPECT_EQ(msh.points, box.points);

  mesh::write_mesh(dir / "box.e", box);
  EXPECT_TRUE(mapped("libhexshape_exodus.so"));
  EXPECT_TRUE(mapped("libexoIIv2c.so"));
  const mesh::MeshFile exo = mesh::read_mesh_file(dir / "box.e");
  EXPECT_EQ(exo.hexes, box.cells);
}

TEST(FormatPlugins, ErrorsInsideAPluginAreOneLineInputErrors) {
  ScratchDir dir;
  write_text(dir / "bad.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n");
  write_text(dir / "bad.e", "not netCDF at all\n");
  for (const char* name : {"bad.msh", "bad.e"}) {
    try {
      mesh::read_mesh_file(dir / name);
      ADD_FAILURE() << name << " was read";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace hexshape::testing
