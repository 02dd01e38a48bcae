#pragma once
// The untangling stage of optimize(): untangle() once with the boundary fixed; with a sliding
// boundary a sequence of tries (untangle_stage.cpp). On one process or, with
// request.untangling.distribution, on one piece of a partitioned mesh, every process running the
// same tries together (the nodes near the tangled cells and those released agree on every piece).
#include "optimizers/optimize.hpp"

#include <memory>

namespace hexshape::optimizers {

// Untangles `mesh` in place. `untangler`: the optimizer that asked for the stage alone (its
// method), or null. `surface`: the surface the boundary slides on (null: fixed); with slide it
// becomes the surface with the nodes released during the stage marked kReleased.
template <int K>
UntangleResult untangle_stage(mesh::CellMesh<K>& mesh, const OptimizeRequest& request, const UntangleOptimizer* untangler,
                              std::shared_ptr<const boundary::SurfaceModel>& surface);

}  // namespace hexshape::optimizers
