// The OpenMesh bridge: quad meshes through OBJ and OFF (exact coordinates, same connectivity),
// the outward boundary surface of a hex mesh, and errors on files OpenMesh cannot read.
#include "mesh/element_geometry.hpp"
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/openmesh_bridge.hpp"
#include "mesh/topology.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace hexshape::testing {
namespace {

Eigen::Vector3d point_of(const mesh::SurfaceMesh& s, mesh::SurfaceMesh::VertexHandle v) {
  const auto& p = s.point(v);
  return {p[0], p[1], p[2]};
}

// Volume enclosed by closed polygons (divergence theorem): each face is split into triangles
// around its centroid, so a face shared by two cells cancels exactly whichever corner the two
// list first; the volume is the sum of c . (p_k x p_k+1) / 6 and positive when faces point out.
double face_volume(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& q : p) c += q;
  c /= static_cast<double>(p.size());
  double volume = 0;
  for (std::size_t k = 0; k < p.size(); ++k) volume += c.dot(p[k].cross(p[(k + 1) % p.size()])) / 6.0;
  return volume;
}

double enclosed_volume(const mesh::SurfaceMesh& s) {
  double volume = 0;
  for (const auto f : s.faces()) {
    std::vector<Eigen::Vector3d> p;
    for (const auto v : s.fv_range(f)) p.push_back(point_of(s, v));
    volume += face_volume(p);
  }
  return volume;
}

double hex_volume(const mesh::HexMesh& m, int cell) {
  double volume = 0;
  for (const auto& face : mesh::kHexFaces) {
    std::vector<Eigen::Vector3d> p;
    for (int corner : face) p.push_back(m.points.col(m.cells[cell][corner]));
    volume += face_volume(p);
  }
  return volume;
}

TEST(OpenMeshBridge, QuadMeshesRoundTripThroughObjAndOff) {
  ScratchDir dir;
  int quad_meshes = 0;
  for (const auto& path : shared_meshes()) {
    mesh::MeshFile file = mesh::read_mesh_file(path);
    if (!file.hexes.empty()) continue;
    ++quad_meshes;
    const mesh::QuadMesh m = mesh::take_quad_mesh(std::move(file));
    for (const char* ext : {".obj", ".off"}) {
      const auto out = dir / (path.stem().string() + ext);
      mesh::write_mesh(out, m);
      expect_same_mesh(m, mesh::read_mesh_file(out), false, out.string());
      EXPECT_TRUE(mesh::read_mesh_file(out).fixed.empty()) << "OpenMesh formats carry no flags";
    }
  }
  EXPECT_GE(quad_meshes, 7);
}

TEST(OpenMeshBridge, StructuredBoxBoundarySurface) {
  const int nx = 3, ny = 4, nz = 2;
  const Eigen::Vector3d lo(-1, 0, 2), hi(2, 1, 2.5);
  mesh::HexMesh box = mesh::structured_box(nx, ny, nz, lo, hi);
  mesh::PerturbOptions perturb;
  perturb.amplitude = 0.4;
  mesh::perturb_free_nodes(box, perturb);  // interior nodes only: the surface stays the box
  std::vector<int> ids;
  const mesh::SurfaceMesh s = mesh::boundary_surface(box, &ids);
  EXPECT_EQ(s.n_faces(), static_cast<std::size_t>(2 * (nx * ny + ny * nz + nx * nz)));
  const int boundary_nodes = (nx + 1) * (ny + 1) * (nz + 1) - (nx - 1) * (ny - 1) * (nz - 1);
  EXPECT_EQ(s.n_vertices(), static_cast<std::size_t>(boundary_nodes));
  ASSERT_EQ(ids.size(), s.n_vertices());
  for (const auto v : s.vertices())
    EXPECT_TRUE((point_of(s, v).array() == box.points.col(ids[v.idx()]).array()).all());
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  for (const auto f : s.faces()) {
    Eigen::Matrix<double, 3, 4> x;
    int k = 0;
    for (const auto v : s.fv_range(f)) x.col(k++) = point_of(s, v);
    ASSERT_EQ(k, 4);
    const Eigen::Vector3d normal = (x.col(2) - x.col(0)).cross(x.col(3) - x.col(1));
    EXPECT_GT(normal.dot(x.rowwise().mean() - centre), 0.0) << "face " << f.idx() << " points inward";
  }
  const double volume = (hi - lo).prod();
  EXPECT_NEAR(enclosed_volume(s), volume, 1e-12 * volume);
  EXPECT_TRUE(s.is_boundary(s.vertex_handle(0)) == false) << "a closed surface has no boundary";

  ScratchDir dir;
  for (const char* ext : {"surface.obj", "surface.off"}) {
    mesh::write_openmesh(dir / ext, s);
    const mesh::MeshFile back = mesh::read_mesh_file(dir / ext);
    EXPECT_EQ(back.quads.size(), s.n_faces()) << ext;
    EXPECT_EQ(back.other_cells, 0u);
    ASSERT_EQ(back.points.cols(), static_cast<Eigen::Index>(s.n_vertices()));
    for (const auto v : s.vertices())
      EXPECT_TRUE((back.points.col(v.idx()).array() == point_of(s, v).array()).all()) << ext;
    int f = 0;
    for (const auto face : s.faces()) {
      int k = 0;
      for (const auto v : s.fv_range(face)) EXPECT_EQ(back.quads[f][k++], v.idx());
      ++f;
    }
  }
}

// A real unstructured mesh: its boundary is closed, oriented outward, and encloses the volume
// of its hexes (both computed with the same split of each face).
TEST(OpenMeshBridge, SharedHexMeshBoundaryIsClosedAndOutward) {
  for (const char* name : {"gmsh/cube_subdiv.vtk", "gmsh/sphere_subdiv.vtk", "mesquite/1000hex-block-internal-bias.vtk"}) {
    SCOPED_TRACE(name);
    const mesh::HexMesh m = mesh::take_hex_mesh(mesh::read_mesh_file(shared_mesh(name)));
    const mesh::HexTopology t = mesh::build_topology(m);
    const mesh::SurfaceMesh s = mesh::boundary_surface(m);
    EXPECT_EQ(s.n_faces(), t.boundary_faces.size());
    for (const auto v : s.vertices()) EXPECT_FALSE(s.is_boundary(v));
    double volume = 0;
    for (int c = 0; c < m.num_cells(); ++c) volume += hex_volume(m, c);
    EXPECT_GT(enclosed_volume(s), 0.0);
    EXPECT_NEAR(enclosed_volume(s), volume, 1e-12 * volume);
  }
}

TEST(OpenMeshBridge, ObjWithOtherFacesCountsThem) {
  ScratchDir dir;
  write_text(dir / "mixed.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 2 3 4\nf 2 5 3\n");
  const mesh::MeshFile f = mesh::read_mesh_file(dir / "mixed.obj");
  EXPECT_EQ(f.quads.size(), 1u);
  EXPECT_EQ(f.other_cells, 1u);
  EXPECT_EQ(f.points.cols(), 5);
}

TEST(OpenMeshBridge, UnreadableFilesAreOneLineErrors) {
  ScratchDir dir;
  write_text(dir / "garbage.obj", std::string("\x01\x02 not an obj \xff\n", 17));
  write_text(dir / "garbage.off", "OFF\n3 1 0\n0 0 0\n1 1\n");
  write_text(dir / "empty.off", "");
  std::filesystem::create_directory(dir / "folder.obj");
  write_text(dir / "garbage.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n1 2\n");
  for (const char* name : {"missing.obj", "garbage.obj", "garbage.off", "empty.off", "folder.obj", "garbage.ply"}) {
    SCOPED_TRACE(name);
    const std::string path = (dir / name).string();
    const bool ours = std::string(name).find("garbage.o") == 0;  // OBJ/OFF errors name the line
    ::testing::internal::CaptureStderr();
    expect_input_error([&] { mesh::read_mesh_file(path); }, path, ours ? Place::kLine : Place::kFile);
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "OpenMesh's own messages leak to stderr";
  }
}

TEST(OpenMeshBridge, NonManifoldQuadsAreRefused) {
  mesh::QuadMesh m = mesh::structured_rectangle(1, 1);
  m.cells.push_back(m.cells[0]);  // the same quad twice: every edge used three ways
  m.cells.push_back({0, 1, 2, 3});
  ::testing::internal::CaptureStderr();
  EXPECT_THROW(mesh::to_surface(m), InputError);
  ::testing::internal::GetCapturedStderr();
}

TEST(OpenMeshBridge, WriteFailureLeavesNoFile) {
  ScratchDir dir;
  const mesh::QuadMesh m = mesh::structured_rectangle(2, 2);
  ::testing::internal::CaptureStderr();
  EXPECT_THROW(mesh::write_openmesh(dir / "missing" / "out.obj", m), InputError);
  ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace hexshape::testing
