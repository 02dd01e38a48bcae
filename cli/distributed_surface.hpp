#pragma once
// `--boundary slide` in a distributed run (cli/distributed.cpp). Every rank builds the model of
// the whole input boundary (boundary/surface_model.hpp) from the boundary faces of every rank's
// own cells, gathered to all (one all-gather at the start: 7 ints and 12 doubles per boundary
// quad), in the order a single process lists them, so the patches, curves, corners and trees
// are the single process's on every rank and a node shared by pieces has the same kind and
// patch or curve on each; each rank then keeps the view of its piece's nodes
// (SurfaceModel::renumbered), sharing the trees. The boundary, not the volume: a rank holds
// O(boundary quads) of it (bench/README.md and DESIGN.md: the cost at 10^9 hexes).
#ifdef HEXSHAPE_WITH_MPI
#include "boundary/surface_deviation.hpp"
#include "boundary/surface_model.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"

#include <memory>
#include <optional>
#include <vector>

namespace hexshape::cli {

// The boundary quads of the whole mesh of which `piece` is one piece (the current positions of
// its nodes), with the global id of each point (increasing) in `global_ids`; the tangled hexes'
// edges and the bounding-box diagonal (over the pieces' nodes) when `with_defects`.
boundary::BoundaryQuads gather_boundary(const parallel::Communicator& comm, const parallel::Piece<8>& piece, bool with_defects,
                                        std::vector<int>& global_ids);

// The input surface of the whole mesh seen from `piece` (its nodes, local numbering). Throws the
// single process's InputError (the same on every rank) for a boundary that is not a closed
// manifold or a feature angle out of range. `diagonal`, when given: the model's bounding-box
// diagonal, as one process measures it on the whole file (unused points too, which no piece
// holds; whole_mesh_diagonal); otherwise that of the pieces' nodes.
std::shared_ptr<const boundary::SurfaceModel> piece_surface(const parallel::Communicator& comm, const parallel::Piece<8>& piece,
                                                            double feature_angle, std::optional<double> diagonal = std::nullopt);

// The diagonal boundary::SurfaceModel takes from a whole mesh: the bounding box of all its points,
// used by a cell or not (a MEDIT file may list points no hex uses: 13 of dragon_in's 18 147,
// which make its diagonal 78.2948 against 78.2347 over the used ones; the polish's off-surface
// limit and pull-back radius are fractions of it).
double whole_mesh_diagonal(const mesh::HexMesh& mesh);

}  // namespace hexshape::cli
#endif
