#pragma once
// What Exodus II, gmsh and MEDIT files carry beside points and cells: element blocks (gmsh: entities
// with their physical groups), node sets, side sets and physical names; MEDIT: the reference number
// of every vertex, hex and quad (a MEDIT hex mesh's Quadrilaterals are its boundary faces, kept in
// other_quads below). The readers fill it and the
// writers of the same formats put it back, so a file read, optimized (points moved) and written
// keeps its blocks and sets. It travels with a mesh as a shared, read-only pointer; a writer uses
// it only when it still fits the mesh (same number of points and of cells of each block's kind).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace hexshape::mesh {

struct CellBlock {
  long long id = 0;      // Exodus block id; gmsh: the elementary entity's tag
  std::string name;      // Exodus block name; gmsh: the first physical group's name, or ""
  std::string type;      // as the file named it: "HEX8", "SHELL4", ... (gmsh: "hexahedron", "quadrangle")
  int corners = 8;       // 8: the block's cells are hexes, 4: quads
  std::size_t first = 0;  // the block's cells are [first, first + count) of the file's hexes (or quads)
  std::size_t count = 0;
  std::vector<int> physical;  // gmsh: the physical group tags of the entity
};

struct NodeSet {
  long long id = 0;
  std::string name;
  std::vector<int> nodes;  // 0-based point indices
};

// Exodus side set: element i (1-based, numbered through the blocks in file order), side s (1-based,
// in Exodus's side numbering of that element type). Distribution factors are not kept.
struct SideSet {
  long long id = 0;
  std::string name;
  std::vector<long long> elements;
  std::vector<int> sides;
};

struct PhysicalName {
  int dim = 0;
  int tag = 0;
  std::string name;
};

struct MeshGroups {
  std::string format;  // "exodus", "gmsh" or "medit": which file the groups came from
  int num_dim = 3;     // Exodus: the file's spatial dimension (2 for planar quad files)
  double msh_version = 4.1;  // gmsh: the file's format version, written back by default
  std::size_t num_points = 0;
  std::vector<CellBlock> blocks;        // in file order
  std::vector<NodeSet> node_sets;       // Exodus node sets; gmsh: the nodes of each physical group
  std::vector<SideSet> side_sets;       // Exodus only
  std::vector<PhysicalName> physical_names;  // gmsh only
  // The cells of the kind a CellMesh did not take (the quads of a hex mesh, the hexes of a quad
  // mesh), so the blocks holding them are written back unchanged (their nodes move with the mesh).
  std::vector<std::array<int, 8>> other_hexes;
  std::vector<std::array<int, 4>> other_quads;
  // MEDIT only: reference numbers, per vertex and per hex and quad of the file in file order (the
  // cells of a CellMesh and the other_* cells above, whichever kind the mesh took).
  std::vector<int> vertex_refs, hex_refs, quad_refs;

  std::size_t cells_of_kind(int corners) const {
    std::size_t n = 0;
    for (const auto& b : blocks)
      if (b.corners == corners) n += b.count;
    return n;
  }
  const NodeSet* node_set(const std::string& name) const {
    for (const auto& s : node_sets)
      if (s.name == name) return &s;
    return nullptr;
  }
};

}  // namespace hexshape::mesh
