#include "optimizers/culling.hpp"

#include "optimizers/node_map.hpp"

#include <cstdint>

namespace hexshape::optimizers {

template <int K>
ActiveSet cull(const mesh::CellMesh<K>& mesh, const mesh::Topology<K>& topology,
               const std::vector<metrics::ElementQuality>& qualities, const ProblemOptions& options) {
  const int m = mesh.num_cells();
  const mesh::FreeNodes all_free = movable_nodes(mesh, topology, options.surface.get());
  std::vector<std::uint8_t> candidate(mesh.num_points(), !options.cull);
  if (options.cull)
    for (int c = 0; c < m; ++c)
      if (qualities[c].tangled || element_condition(qualities[c], options.measure) >= options.p)
        for (int v : mesh.cells[c]) candidate[v] = 1;
  ActiveSet set;
  set.free.index.assign(mesh.num_points(), -1);
  for (int v : all_free.nodes)
    if (candidate[v]) {
      set.free.index[v] = set.free.size();
      set.free.nodes.push_back(v);
    }
  std::vector<std::uint8_t> in_e(m, !options.cull);
  for (int v : set.free.nodes)
    for (int i = topology.node_offsets[v]; i < topology.node_offsets[v + 1]; ++i) in_e[topology.node_cells[i]] = 1;
  set.active_cells.reserve(options.cull ? 0 : m);
  for (int c = 0; c < m; ++c)
    if (in_e[c]) set.active_cells.push_back(c);
  return set;
}

template ActiveSet cull(const mesh::CellMesh<8>&, const mesh::Topology<8>&, const std::vector<metrics::ElementQuality>&,
                        const ProblemOptions&);
template ActiveSet cull(const mesh::CellMesh<4>&, const mesh::Topology<4>&, const std::vector<metrics::ElementQuality>&,
                        const ProblemOptions&);

}  // namespace hexshape::optimizers
