#include "optimizers/untangle_stage.hpp"

#include "mesh/element_geometry.hpp"
#include "optimizers/distribution.hpp"

#include <cstdint>
#include <vector>

namespace hexshape::optimizers {
namespace {

// Distributed: every node of the piece takes its owner's flag (one exchange). An owned node's
// flag is right, all the cells around it being in the piece; a ghost node's may miss cells.
void take_owners_flags(const Distribution* d, std::vector<std::uint8_t>& flags) {
  if (!d) return;
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(flags.size()));
  for (std::size_t v = 0; v < flags.size(); ++v) f(0, static_cast<Eigen::Index>(v)) = flags[v];
  d->group->exchange(f);
  for (std::size_t v = 0; v < flags.size(); ++v) flags[v] = f(0, static_cast<Eigen::Index>(v)) != 0.0;
}

// The nodes of the cells of `mesh` with a corner determinant <= 0 (`rings` = 0), or those within
// `rings` layers of cells around them; on a piece, the whole mesh's flags of its nodes.
template <int K>
std::vector<std::uint8_t> near_tangled_cells(const mesh::CellMesh<K>& mesh, int rings, const Distribution* d) {
  std::vector<std::uint8_t> near(mesh.num_points(), 0);
  for (int c = 0; c < mesh.num_cells(); ++c)
    if (mesh::cell_tangled(mesh::cell_points(mesh, c)))
      for (int v : mesh.cells[c]) near[v] = 1;
  take_owners_flags(d, near);
  for (int r = 0; r < rings; ++r) {
    std::vector<std::uint8_t> grown = near;
    for (const auto& cell : mesh.cells) {
      bool touches = false;
      for (int v : cell) touches |= near[v] != 0;
      if (touches)
        for (int v : cell) grown[v] = 1;
    }
    near = std::move(grown);
    take_owners_flags(d, near);
  }
  return near;
}

// Nodes within this many layers of cells of a tangled cell move in a local try (below).
constexpr int kLocalRings = 2;

}  // namespace

// With a surface (boundary slide), in order, each try from what the previous one left and only
// while cells stay tangled:
//   1. Knupp's method (auto; a named method as asked), every free node sliding;
//   2. local: the same with only the nodes within kLocalRings layers of the tangled cells free;
//   3. local, the nodes of the cells still tangled released (free to leave the surface: a hex
//      with three faces on a smooth part of the surface has a flat corner);
//   4. every node free again, those of the cells still tangled released (`surface` becomes the
//      input's surface with them released), Knupp's method, then (auto) regularized-then-Knupp's.
// Why local tries: Knupp's beta and its trade between corners below beta are over the whole
// mesh, so a few nearly untangled cells (determinants -1e-4 of the mean) stall it among the
// thousands of corners below beta elsewhere; over the cells near them its beta is theirs. On
// armadillo_in the whole-mesh tries stalled with 1 cell left, the local try untangled it in
// 100 iterations (2026-12-20, bench/README.md).
template <int K>
UntangleResult untangle_stage(mesh::CellMesh<K>& mesh, const OptimizeRequest& request, const UntangleOptimizer* untangler,
                              std::shared_ptr<const boundary::SurfaceModel>& surface) {
  UntangleOptions u = request.untangling;
  if (untangler && untangler->method()) u.method = *untangler->method();
  u.time_limit = std::min(u.time_limit, request.options.time_limit);
  u.interrupt = request.options.interrupt;
  u.progress = request.options.progress;
  u.threads = request.problem.threads;
  u.surface = surface;
  const Distribution* d = u.distribution.get();
  // Sliding, auto runs Knupp's method alone first, and the regularized method (then Knupp's) only
  // from what Knupp's leaves: Knupp's moves only the nodes near tangled cells, so the rest of a
  // real mesh's boundary stays where it was, and on dragon_in (whose first try is impossible: 2
  // tangled hexes have a corner no free node touches) the released try took 62 s with Knupp's
  // against 176 s with regularized-then-Knupp's (2026-12-19, bench/README.md).
  const bool knupp_first = surface && !untangler && u.method == UntangleMethod::kAuto;
  if (knupp_first) u.method = UntangleMethod::kKnupp;
  UntangleResult result = untangle(mesh, u);
  const double time_limit = u.time_limit;
  // Distributed, the status and the success are the same on every process (reduced in untangle()).
  const auto can_go_on = [&]() {
    const Status status = result.summary.status;
    return !result.success() && status != Status::kInterrupted && status != Status::kTimeLimit;
  };
  // One more try on `on` (the mesh `result` left, or a copy of it with more nodes fixed), its
  // figures added to result's; the mesh ends at the try's result.
  const auto again = [&](mesh::CellMesh<K>& on, UntangleOptions& options) {
    if (!can_go_on()) return;
    options.time_limit = time_limit - result.summary.wall_seconds;
    UntangleResult next = untangle(on, options);
    if (&on != &mesh) mesh.points = on.points;
    next.before = result.before;
    next.summary.iterations += result.summary.iterations;
    next.summary.evaluations += result.summary.evaluations;
    next.summary.wall_seconds += result.summary.wall_seconds;
    next.summary.cpu_seconds += result.summary.cpu_seconds;
    next.stages.insert(next.stages.begin(), result.stages.begin(), result.stages.end());
    result = std::move(next);
  };
  if constexpr (K == 8) {
    if (surface && !untangler && can_go_on()) {
      // Released nodes stay released in every later try and in the shape stages (they may be off
      // the surface by then): the set only grows, and the surface is the input's with them released.
      std::vector<std::uint8_t> released(mesh.num_points(), 0);
      const std::shared_ptr<const boundary::SurfaceModel> input_surface = surface;
      const auto release_tangled = [&]() {
        const std::vector<std::uint8_t> near = near_tangled_cells(mesh, 0, d);
        std::vector<int> nodes;
        for (int v = 0; v < mesh.num_points(); ++v) {
          released[v] |= near[v];
          if (released[v]) nodes.push_back(v);
        }
        surface = std::make_shared<const boundary::SurfaceModel>(input_surface->with_released(nodes));
        u.surface = surface;
      };
      const auto local_try = [&]() {
        mesh::CellMesh<K> local = mesh;
        const std::vector<std::uint8_t> near = near_tangled_cells(mesh, kLocalRings, d);
        local.fixed.assign(mesh.num_points(), 0);
        for (int v = 0; v < mesh.num_points(); ++v) local.fixed[v] = !near[v] || (mesh.has_fixed() && mesh.fixed[v]);
        again(local, u);
      };
      local_try();
      if (can_go_on()) {
        release_tangled();
        local_try();
      }
      if (can_go_on()) {
        release_tangled();
        again(mesh, u);
      }
    }
  }
  if (knupp_first) {
    u.method = UntangleMethod::kAuto;
    again(mesh, u);
  }
  return result;
}

template UntangleResult untangle_stage(mesh::CellMesh<8>&, const OptimizeRequest&, const UntangleOptimizer*,
                                       std::shared_ptr<const boundary::SurfaceModel>&);
template UntangleResult untangle_stage(mesh::CellMesh<4>&, const OptimizeRequest&, const UntangleOptimizer*,
                                       std::shared_ptr<const boundary::SurfaceModel>&);

}  // namespace hexshape::optimizers
