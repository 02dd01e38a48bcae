#pragma once
// Culling (paper, Section 4) as a pure function of the mesh and the options: the free nodes are
// the movable nodes (node_map.hpp: not fixed, not on the boundary unless it slides) of the elements whose condition (by the options' measure) is
// >= p or that are tangled, and the active list E holds every element with a free node: the bad
// elements and all their neighbours, exactly the elements that can move. (The paper's counts fit
// this reading: 88 bad hexes, 798 kept, 294 free nodes.) Without culling every free node of the
// mesh moves and E is the whole mesh.
#include "mesh/cell_mesh.hpp"
#include "mesh/topology.hpp"
#include "metrics/quality.hpp"
#include "optimizers/problem.hpp"

#include <vector>

namespace hexshape::optimizers {

struct ActiveSet {
  mesh::FreeNodes free;           // the nodes that move, in increasing id
  std::vector<int> active_cells;  // E, in increasing order
};

// `qualities` are the mesh's cell qualities (metrics::cell_qualities), passed in because the
// Problem also needs them.
template <int K>
ActiveSet cull(const mesh::CellMesh<K>& mesh, const mesh::Topology<K>& topology,
               const std::vector<metrics::ElementQuality>& qualities, const ProblemOptions& options);

// The element condition number by the measure: worst corner or RMS over corners.
inline double element_condition(const metrics::ElementQuality& q, ElementMeasure m) {
  return m == ElementMeasure::kWorstCorner ? q.worst_condition : q.rms_condition;
}

}  // namespace hexshape::optimizers
