#pragma once
// The scaled-Jacobian polish: a stage after the shape stage that raises the smallest scaled
// Jacobians of a hex mesh without raising its worst condition number. The condition objective
// (even as an L^q continuation) trades the SJ of a few cells for a lower worst kappa; the field
// judges a hex mesh first by its minimum SJ, so this stage takes back what can be taken back.
//
// Node by node, colour by colour (node_colouring.hpp: no two nodes of one colour share a cell,
// so the nodes of a colour move in parallel and the result does not depend on the thread count;
// distributed, each process moves its own nodes of the colour, then one halo exchange), over
// the free nodes of the cells whose SJ is below `band` above the mesh's minimum: the local
// quality of node v is the smallest SJ over the cells around v (Verdict's hex SJ: the 8 corners and the centre's principal axes). Its ascent
// direction is the shortest vector in the convex hull of the gradients of the nearly active
// corner SJs (those within `active` of the local minimum; Freitag and Plassmann's non-smooth
// max-min step), in the tangent space of its patch or curve for a sliding node. A step is
// accepted, halving from a fraction of the node's shortest edge, only when the local minimum SJ
// rises, no cell around v tangles, and the worst kappa/3 over the corners that depend on v does
// not rise (near the mesh's min SJ: stays within the mesh's worst, `trade_band`; corners near
// the cap constrain the direction too). Sliding nodes are projected onto
// their own patch or curve after each step (SurfaceModel::project); with `off_surface`, a node
// whose sliding steps all fail may leave the surface by a bounded distance instead; with
// `max_deviation`, no step takes the two-sided distance between the boundary and the input's
// surface (the reported Hausdorff distance) past a bound, in either direction.
//
// So the mesh's min SJ never decreases, its worst kappa/3 never increases, and no iterate is
// tangled: the stage only ever improves on what it was given. Hex meshes only (quads: no-op).
#include "boundary/surface_model.hpp"
#include "mesh/cell_mesh.hpp"
#include "optimizers/distribution.hpp"
#include "optimizers/node_colouring.hpp"

#include <Eigen/Core>

#include <atomic>
#include <limits>
#include <memory>
#include <string>

namespace hexshape::optimizers {

struct SjPolishOptions {
  int max_sweeps = 40;
  // A sweep visits the free nodes of the cells whose SJ is below min SJ + band, at most
  // max_visits_per_sweep of them (those whose worst such cell has the lowest SJ, ties by global
  // node id), and the stage at most max_visits in all: the
  // polycube meshes of meshes/real need under 2 000 visits in all, while on a perturbed grid the
  // band holds nearly every node (a 100^3 grid took minutes without the caps). Node visits, not
  // seconds, so that the same input gives the same result.
  double band = 0.15;
  int max_visits_per_sweep = 10000;
  long max_visits = 50000;
  // Corner SJs within this of the local minimum count as active in the ascent direction.
  double active = 0.02;
  // A node whose smallest SJ around it is within this of the mesh's min SJ (at the start of the
  // sweep) may let the worst kappa/3 around it rise up to the mesh's worst (at the start of the
  // sweep); every other node may not raise the worst kappa/3 around it at all. At a corner with
  // three fixed nodes (a boundary cell's) the one free node trades the corner's SJ against its
  // kappa: held to its own kappa, the polish stopped there (screw2: 0.2716 at a corner of kappa/3
  // 2.36 in a mesh whose worst is 2.79). Only the few nodes that set the min SJ trade, so the mean
  // kappa/3 moves little (bench/README.md, "The polish's kappa rule near the min SJ"). 0: none.
  double trade_band = 0.01;
  // Stop when a sweep raises the mesh's min SJ by less than this.
  double tolerance = 1e-4;
  double time_limit = std::numeric_limits<double>::infinity();  // wall seconds
  const std::atomic<bool>* interrupt = nullptr;
  // Set: boundary nodes slide on it (corners stay, unless off_surface); unset: boundary and fixed
  // nodes stay.
  std::shared_ptr<const boundary::SurfaceModel> surface;
  // With a surface: how far (a fraction of its bounding-box diagonal) a sliding node may leave
  // the surface when no step on its patch or curve raises the smallest SJ around it. A cell with
  // three faces on a smooth part of the surface has a flat corner there (SJ near 0) whatever the
  // nodes do on the surface; a corner lifted off it by a fraction of an edge has SJ 0.1-0.3.
  // Released nodes (already off the surface) may not go farther than this or than they are.
  // Corner nodes, which cannot slide, may move in space within it too: while a corner stays, the
  // angle between two of its boundary edges bounds the SJ of a hex corner there (its sine).
  // 0: sliding nodes stay on the surface and corners where they are.
  double off_surface = 0.0;
  // With a surface and `anchor` (the input's points): after the sweeps, a boundary node farther
  // than this (a fraction of the diagonal) from its input position is pulled back towards the
  // sphere of that radius around it, as far as the mesh's min SJ and worst kappa/3 allow (the
  // node then leaves the surface). On a tangled input the untangling may carry a node of a
  // folded boundary far from where it was; the two-sided Hausdorff distance to the input's
  // surface is then set there. 0: no pull.
  double max_displacement = 0.0;
  const Eigen::Matrix3Xd* anchor = nullptr;
  // With a surface and `anchor`: a bound on the two-sided distance between the boundary and the
  // input's (surface_deviation(): every boundary node to the input's quads, every input boundary
  // node to the boundary's quads), a fraction of the diagonal. No move of the polish (sweeps and
  // pull-back) takes a point of either side farther from the other surface than this, or than
  // it was at the start of the polish where it was farther: so the polish never raises the
  // two-sided distance above max(max_deviation, the distance it was given). Each input node is
  // watched through one quad of the boundary (its nearest, re-chosen before every sweep), which
  // only the nodes of that quad move; a step is kept only if the input nodes watched through the
  // quads around the node stay within their bound. Infinity: no bound (only off_surface's).
  double max_deviation = std::numeric_limits<double>::infinity();
  int threads = 0;  // 0: OpenMP's default
  // Set: the mesh is one piece of a partitioned mesh (distribution.hpp; the surface, if any, in
  // the piece's numbering): each process moves the nodes it owns, and the result is the single
  // process's (the pull-back's nodes decided one after another in the single process's order).
  std::shared_ptr<const Distribution> distribution;
  // A visit that moved nothing is not made again while no node of the cells around it has
  // moved and its kappa cap is the same (it would fail again: the same result, sooner). Fixed
  // boundary on one process only (with a surface or distributed it is off whatever this says).
  bool remember_failed_visits = true;
  // Set: the node colours come from this cache (shared with the run's shape stage, whose
  // presmoothing sweeps the same colours: ProblemOptions::colours); unset: computed here.
  std::shared_ptr<NodeColourCache> colours;
};

struct SjPolishReport {
  double min_sj_before = 0, min_sj_after = 0;
  double worst_condition_before = 0, worst_condition_after = 0;  // worst kappa/3
  int sweeps = 0;
  long moves = 0;   // accepted node moves
  long visits = 0;  // node visits over all sweeps
  long skipped = 0; // of those, failed visits not made again (remember_failed_visits)
  int lifted = 0;   // sliding nodes that left the surface (off_surface)
  int pulled = 0;   // boundary nodes pulled back towards their input position (max_displacement)
  // With max_deviation: steps refused because they broke the two-sided bound (over all sweeps
  // and the pull-back; candidate steps that passed every other rule).
  long deviation_refusals = 0;
  double seconds = 0;
};

// d (corner k's scaled Jacobian) / d (node `local` of the hex) and the same for its kappa/3
// (`local` is k or a neighbour of k; zero otherwise), x the hex's nodes in VTK order.
Eigen::Vector3d corner_sj_gradient(const Eigen::Matrix<double, 3, 8>& x, int k, int local);
Eigen::Vector3d corner_kappa_gradient(const Eigen::Matrix<double, 3, 8>& x, int k, int local);

template <int K>
SjPolishReport polish_scaled_jacobian(mesh::CellMesh<K>& mesh, const SjPolishOptions& options);

// The report in one clause for a run's reason ("scaled-Jacobian polish: min SJ a -> b, ...").
std::string describe(const SjPolishReport& report);

}  // namespace hexshape::optimizers
