#pragma once
// VTK XML unstructured grids (.vtu) for ParaView: points, cells, a point array `fixed` and any
// per-cell arrays (quality). Data arrays are written inline, base64 ("binary", UInt64 header)
// or ASCII. The reader takes what this writer and VTK write uncompressed (ascii or inline
// binary); appended or compressed data is refused with a message.
#include "mesh/mesh_file.hpp"

namespace hexshape::mesh {

MeshFile read_vtu(const std::filesystem::path& path);
MeshFile parse_vtu(std::string label, std::string content);

template <int K>
void write_vtu(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options);

}  // namespace hexshape::mesh
