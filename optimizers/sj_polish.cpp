#include "optimizers/sj_polish.hpp"

#include "boundary/surface_deviation.hpp"
#include "mesh/element_geometry.hpp"
#include "mesh/topology.hpp"
#include "optimizers/node_colouring.hpp"
#include "optimizers/node_map.hpp"

#include <Eigen/Dense>
#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cstdint>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <optional>
#include <vector>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A corner whose kappa/3 is above this fraction of the cap constrains the ascent direction.
constexpr double kKappaNear = 0.9;
// A sweep that lowers the shortfall below the band by less than this fraction ends the stage
// (unless it raised the min SJ).
constexpr double kDeficitProgress = 0.01;
// A step must raise the smallest SJ around the node by more than this: gains at the rounding
// level decide nothing real, and accepting them would let a start that differs in the last bits
// (a distributed shape stage's) end elsewhere.
constexpr double kMinGain = 1e-10;
using boundary::NodeKind;
using mesh::kHexCornerNeighbors;


// Corner k of a hex as T = [x_a - x_k, x_b - x_k, x_c - x_k]: its scaled Jacobian
// det T / (L_a L_b L_c) and kappa/3 = |T|_F |cof T|_F / (3 det T) (+infinity when det T <= 0).
struct Corner {
  double sj, kappa;
};

Corner corner_of(const Eigen::Matrix<double, 3, 8>& x, int k) {
  Eigen::Matrix3d T;
  for (int j = 0; j < 3; ++j) T.col(j) = x.col(kHexCornerNeighbors[k][j]) - x.col(k);
  const Eigen::Vector3d c0 = T.col(1).cross(T.col(2)), c1 = T.col(2).cross(T.col(0)), c2 = T.col(0).cross(T.col(1));
  const double det = T.col(0).dot(c0);
  const double lengths = T.col(0).norm() * T.col(1).norm() * T.col(2).norm();
  Corner c;
  c.sj = lengths > 0.0 ? det / lengths : 0.0;
  c.kappa = det > 0.0 ? T.norm() * std::sqrt(c0.squaredNorm() + c1.squaredNorm() + c2.squaredNorm()) / (3.0 * det) : kInf;
  return c;
}

// Chain rule from the corner matrix T to node `local` of the hex: x_k enters every column of
// T with a minus sign, neighbour j only column j.
Eigen::Vector3d to_node(const Eigen::Matrix3d& dT, int k, int local) {
  if (local == k) return -dT.rowwise().sum();
  for (int j = 0; j < 3; ++j)
    if (kHexCornerNeighbors[k][j] == local) return dT.col(j);
  return Eigen::Vector3d::Zero();
}

Eigen::Matrix3d corner_matrix(const Eigen::Matrix<double, 3, 8>& x, int k) {
  Eigen::Matrix3d T;
  for (int j = 0; j < 3; ++j) T.col(j) = x.col(kHexCornerNeighbors[k][j]) - x.col(k);
  return T;
}

Eigen::Matrix3d cofactor(const Eigen::Matrix3d& T) {
  Eigen::Matrix3d C;
  C.col(0) = T.col(1).cross(T.col(2));
  C.col(1) = T.col(2).cross(T.col(0));
  C.col(2) = T.col(0).cross(T.col(1));
  return C;
}

}  // namespace

// With L_j the edge lengths and C_j the cofactor columns (d det / d column j),
//   d SJ / d column j = SJ (C_j / det - T_j / L_j^2).
Eigen::Vector3d corner_sj_gradient(const Eigen::Matrix<double, 3, 8>& x, int k, int local) {
  const Eigen::Matrix3d T = corner_matrix(x, k), C = cofactor(T);
  const double det = T.col(0).dot(C.col(0));
  const Eigen::Vector3d l = T.colwise().squaredNorm().transpose();
  const double sj = det / std::sqrt(l.prod());
  Eigen::Matrix3d d;
  for (int j = 0; j < 3; ++j) d.col(j) = sj * (C.col(j) / det - T.col(j) / l[j]);
  return to_node(d, k, local);
}

// kappa/3 = sqrt(a b) / (3 det) with a = |T|^2 and b = |cof T|^2 = (a^2 - |T^T T|^2) / 2, so
//   d kappa / d T = kappa (T / a + (a T - T T^T T) / b - C / det).
Eigen::Vector3d corner_kappa_gradient(const Eigen::Matrix<double, 3, 8>& x, int k, int local) {
  const Eigen::Matrix3d T = corner_matrix(x, k), C = cofactor(T);
  const double det = T.col(0).dot(C.col(0));
  const double a = T.squaredNorm(), b = C.squaredNorm();
  const double kappa = std::sqrt(a * b) / (3.0 * det);
  const Eigen::Matrix3d d = kappa * (T / a + (a * T - T * (T.transpose() * T)) / b - C / det);
  return to_node(d, k, local);
}

namespace {

// Verdict's centre term of the hex SJ: the determinant of the unit principal axes.
double centre_sj(const Eigen::Matrix<double, 3, 8>& p) {
  Eigen::Matrix3d X;
  X.col(0) = (p.col(1) - p.col(0)) + (p.col(2) - p.col(3)) + (p.col(5) - p.col(4)) + (p.col(6) - p.col(7));
  X.col(1) = (p.col(3) - p.col(0)) + (p.col(2) - p.col(1)) + (p.col(7) - p.col(4)) + (p.col(6) - p.col(5));
  X.col(2) = (p.col(4) - p.col(0)) + (p.col(5) - p.col(1)) + (p.col(6) - p.col(2)) + (p.col(7) - p.col(3));
  for (int j = 0; j < 3; ++j) {
    const double n = X.col(j).norm();
    if (!(n > 0.0)) return 0.0;
    X.col(j) /= n;
  }
  return X.determinant();
}

// The hex's SJ (corners and centre) and its worst kappa/3, each corner computed once.
Corner cell_sj_kappa(const Eigen::Matrix<double, 3, 8>& x) {
  Corner cell{centre_sj(x), 0.0};
  for (int k = 0; k < 8; ++k) {
    const Corner c = corner_of(x, k);
    cell.sj = std::min(cell.sj, c.sj);
    cell.kappa = std::max(cell.kappa, c.kappa);
  }
  return cell;
}

// Corners of a hex that depend on local node `local`: the node's own and its three neighbours'.
bool depends(int k, int local) {
  return k == local || kHexCornerNeighbors[k][0] == local || kHexCornerNeighbors[k][1] == local ||
         kHexCornerNeighbors[k][2] == local;
}

// The shortest vector in the convex hull of the columns of G (Gilbert's algorithm): for every
// column g, g . z >= |z|^2, so a small step along z raises every active SJ at once.
Eigen::Vector3d min_norm_point(const std::vector<Eigen::Vector3d>& G) {
  Eigen::Vector3d z = G.front();
  for (int it = 0; it < 100; ++it) {
    int best = 0;
    double lowest = kInf;
    for (int i = 0; i < static_cast<int>(G.size()); ++i) {
      const double d = G[i].dot(z);
      if (d < lowest) {
        lowest = d;
        best = i;
      }
    }
    const double zz = z.squaredNorm();
    if (zz - lowest <= 1e-12 * zz) break;
    const Eigen::Vector3d e = z - G[best];
    const double t = std::clamp(z.dot(e) / e.squaredNorm(), 0.0, 1.0);
    z -= t * e;
  }
  return z;
}

class Polisher {
 public:
  Polisher(mesh::HexMesh& mesh, const SjPolishOptions& options)
      : mesh_(mesh), options_(options), topology_(mesh::build_topology(mesh)) {
    const mesh::FreeNodes free = movable_nodes(mesh, topology_, options.surface.get());
    free_ = free.index;
    threads_ = options.threads > 0 ? options.threads : omp_get_max_threads();
    // A piece lists the cells around a node in its own order; the ascent direction depends on the
    // order of the corner gradients, so they come in the whole mesh's cell order.
    if (const Distribution* d = options.distribution.get(); d && !d->global_cell.empty())
      for (int v = 0; v < mesh.num_points(); ++v) {
        std::vector<std::pair<int, int>> around;
        for (int e = topology_.node_offsets[v]; e < topology_.node_offsets[v + 1]; ++e)
          around.push_back({d->global_cell[topology_.node_cells[e]], e});
        std::sort(around.begin(), around.end());
        std::vector<int> cells;
        std::vector<std::uint8_t> corners;
        for (const auto& [id, e] : around) {
          cells.push_back(topology_.node_cells[e]);
          corners.push_back(topology_.node_corners[e]);
        }
        std::copy(cells.begin(), cells.end(), topology_.node_cells.begin() + topology_.node_offsets[v]);
        std::copy(corners.begin(), corners.end(), topology_.node_corners.begin() + topology_.node_offsets[v]);
      }
    if (options.surface && options.off_surface > 0.0) {
      off_limit_ = options.off_surface * options.surface->diagonal();
      off_.assign(mesh.num_points(), 0);
      for (int v = 0; v < mesh.num_points(); ++v) {
        off_[v] = options.surface->kind(v) == NodeKind::kReleased;
        // Corners move too, in space only (improve() below): their index is any non-negative.
        const bool used = topology_.node_offsets[v + 1] > topology_.node_offsets[v];
        const bool fixed = mesh.has_fixed() && mesh.fixed[v] != 0;
        if (options.surface->kind(v) == NodeKind::kCorner && used && !fixed) free_[v] = mesh.num_points();
      }
    }
    // Remembering failed visits needs every move of a node around v to be seen here: not with
    // a surface (lifting, the pull-back, the two-sided bound's witnesses) nor distributed (the
    // exchange moves the ghost nodes).
    if (options.remember_failed_visits && !options.surface && !options.distribution) {
      moved_at_.assign(mesh.num_points(), -1);
      failed_at_.assign(mesh.num_points(), -1);
      failed_cap_.assign(mesh.num_points(), 0.0);
      failed_trade_.assign(mesh.num_points(), 0);
    }
  }

  SjPolishReport run() {
    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    const Distribution* d = options_.distribution.get();
    const Reduction& reduce = d ? static_cast<const Reduction&>(*d->group) : Reduction::local();
    const int m = mesh_.num_cells(), np = mesh_.num_points(), own = d ? d->own_cells : m, threads = threads_;
    std::vector<double> sj(m), kappa(m);
    double threshold = kInf, deficit = 0.0;
    // The points the cells were last measured at (none yet): a sweep moves a few nodes, so only
    // the cells with a node that moved since (here, in pull_back, or on another process, through
    // the exchange) are measured again; the others' SJ and kappa are those bits already.
    Eigen::Matrix3Xd measured;
    std::vector<std::uint8_t> moved(np, 1);
    // Every cell's SJ (a piece's ghost cells too: they order the nodes they share with own
    // cells); the figures over the own cells, reduced. The shortfall below the band is summed
    // in fixed point (units of 2^-24), so that it is exact: the same for any thread count or
    // partition.
    auto measure = [&] {
      if (measured.cols() == np) {
#pragma omp parallel for schedule(static) num_threads(threads)
        for (int v = 0; v < np; ++v) moved[v] = mesh_.points.col(v) != measured.col(v);
      }
      double worst = 0.0, lowest = kInf;
      long long below = 0;
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : worst) reduction(min : lowest) reduction(+ : below)
      for (int c = 0; c < m; ++c) {
        const auto& cell = mesh_.cells[c];
        if (std::any_of(cell.begin(), cell.end(), [&](int v) { return moved[v] != 0; })) {
          const Corner q = cell_sj_kappa(mesh::cell_points(mesh_, c));
          sj[c] = q.sj;
          kappa[c] = q.kappa;
        }
        if (c >= own) continue;
        worst = std::max(worst, kappa[c]);
        lowest = std::min(lowest, sj[c]);
        if (threshold < kInf) below += std::llround(std::ldexp(std::max(0.0, threshold - sj[c]), 24));
      }
      measured = mesh_.points;
      double maxima[2] = {worst, -lowest}, sums[1] = {static_cast<double>(below)};
      reduce.max(maxima, 2);
      reduce.sum(sums, 1);
      deficit = sums[0];
      return std::pair{-maxima[1], maxima[0]};
    };
    SjPolishReport report;
    std::tie(report.min_sj_before, report.worst_condition_before) = measure();
    report.min_sj_after = report.min_sj_before;
    report.worst_condition_after = report.worst_condition_before;
    if (!(report.min_sj_before > 0.0) || !std::isfinite(report.worst_condition_before)) {
      report.seconds = elapsed();
      return report;  // tangled: not this stage's job
    }
    // No SJ exceeds 1, so within `tolerance` of it a sweep can raise the min SJ by less than the
    // tolerance, and every cell's shortfall below the band stays above band - tolerance, so the
    // total shortfall falls by less than kDeficitProgress: the first sweep would end the stage
    // having gained nothing that counts. A mesh that converged to the ideal skips it (on the
    // biased Mesquite block, 729 visits that each end at a stationary point).
    if (1.0 - report.min_sj_before < options_.tolerance && options_.tolerance < kDeficitProgress * options_.band) {
      report.seconds = elapsed();
      return report;
    }
    const bool bounded = options_.surface && options_.anchor && options_.max_deviation < kInf;
    if (bounded) setup_bound();
    double lowest = report.min_sj_before;
    // Progress: the min SJ, or the total shortfall of the cells below the first sweep's band
    // (a min SJ pinned by fixed nodes does not stop the rest of the low tail from rising).
    threshold = lowest + options_.band;
    measure();
    NodeColourCache own_colours;
    const NodeColours& colours = (options_.colours ? *options_.colours : own_colours).colours<8>(mesh_.cells, mesh_.num_points(), d);
    long moves = 0;
    for (int sweep = 0; sweep < options_.max_sweeps; ++sweep) {
      const long cap = std::min<long>(options_.max_visits_per_sweep, options_.max_visits - report.visits);
      if (cap <= 0) break;  // the visits are spent
      // The same on every process (reduced figures), so the distributed pass moves the same nodes.
      sweep_lowest_ = lowest;
      sweep_worst_ = report.worst_condition_after;
      const std::vector<int> nodes = worst_nodes(sj, lowest + options_.band, cap, reduce);
      if (bounded && sweep > 0) assign_witnesses(false);
      // The visits of each colour over all processes.
      std::vector<double> per_colour(colours.count, 0.0);
      for (int v : nodes) per_colour[colours.colour[v]] += 1.0;
      reduce.sum(per_colour.data(), colours.count);
      if (std::all_of(per_colour.begin(), per_colour.end(), [](double n) { return n == 0.0; }))
        break;  // nothing in the band can move
      bool stopped = false;
      const std::vector<std::vector<int>> groups = group_by_colour(nodes, colours);
      for (int c = 0; c < colours.count && !stopped; ++c) {
        const std::vector<int>& group = groups[c];
        const int n = static_cast<int>(group.size());
        long accepted = 0;
        ++colour_step_;
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads) reduction(+ : accepted) if (n >= 64)
        for (int t = 0; t < n; ++t) accepted += improve(group[t]);
        moves += accepted;
        report.visits += static_cast<long>(per_colour[c]);
        if (d) d->group->exchange(mesh_.points);
        const bool stop = elapsed() > options_.time_limit || (options_.interrupt && options_.interrupt->load(std::memory_order_relaxed));
        stopped = reduce.max_of(stop ? 1.0 : 0.0) > 0.0;
      }
      ++report.sweeps;
      const double before = lowest, deficit_before = deficit;
      std::tie(lowest, report.worst_condition_after) = measure();
      report.min_sj_after = lowest;
      if (stopped || (lowest - before < options_.tolerance && deficit > (1.0 - kDeficitProgress) * deficit_before)) break;
    }
    if (!off_.empty() && options_.anchor && options_.max_displacement > 0.0) {
      report.pulled = pull_back(report.min_sj_after, report.worst_condition_after);
      if (report.pulled > 0) std::tie(report.min_sj_after, report.worst_condition_after) = measure();
    }
    double counts[4] = {static_cast<double>(moves), static_cast<double>(lifted_), static_cast<double>(refusals_),
                        static_cast<double>(skipped_)};
    reduce.sum(counts, 4);
    report.skipped = static_cast<long>(counts[3]);
    report.moves = static_cast<long>(counts[0]);
    report.lifted = static_cast<int>(counts[1]);
    report.deviation_refusals = static_cast<long>(counts[2]);
    report.seconds = elapsed();
    return report;
  }

 private:
  // The free nodes (this process's own, distributed) of the cells below `band`, at most `cap`
  // of them over all processes: those whose worst such cell has the lowest SJ, ties by global
  // node id. The cut is found by bisection over the keys' order with counts reduced over the
  // processes, so the set is the one a single process picks from the whole mesh.
  std::vector<int> worst_nodes(const std::vector<double>& sj, double band, long cap, const Reduction& reduce) const {
    const Distribution* d = options_.distribution.get();
    struct Candidate {
      double key;  // the SJ of the node's worst cell below the band (positive: untangled)
      int id;      // global node id
      int node;
      bool operator<(const Candidate& o) const { return key != o.key ? key < o.key : id < o.id; }
    };
    std::vector<Candidate> candidates;
    for (int v = 0; v < mesh_.num_points(); ++v) {
      if (free_[v] < 0 || (d && !d->owned[v])) continue;
      double key = kInf;
      for (int e = topology_.node_offsets[v]; e < topology_.node_offsets[v + 1]; ++e)
        if (const double s = sj[topology_.node_cells[e]]; s < band) key = std::min(key, s);
      if (key < kInf) candidates.push_back({key, d && !d->global_node.empty() ? d->global_node[v] : v, v});
    }
    std::sort(candidates.begin(), candidates.end());
    const auto count = [&](auto&& at_most) {
      double n = static_cast<double>(std::partition_point(candidates.begin(), candidates.end(), at_most) - candidates.begin());
      reduce.sum(&n, 1);
      return static_cast<long>(n);
    };
    std::vector<int> nodes;
    if (count([](const Candidate&) { return true; }) > cap) {
      // The smallest key t with at least cap keys <= t (positive doubles order as their bits).
      const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
      std::uint64_t lo = 0, hi = bits(reduce.max_of(candidates.empty() ? 0.0 : candidates.back().key));
      while (lo < hi) {
        const std::uint64_t mid = lo + (hi - lo) / 2;
        const double t = std::bit_cast<double>(mid);
        if (count([&](const Candidate& c) { return c.key <= t; }) >= cap) hi = mid;
        else lo = mid + 1;
      }
      const double t = std::bit_cast<double>(hi);
      // Then the smallest id g with cap nodes of key < t, or key t and id <= g.
      long lo_id = 0, hi_id = std::numeric_limits<int>::max();
      while (lo_id < hi_id) {
        const long mid = lo_id + (hi_id - lo_id) / 2;
        if (count([&](const Candidate& c) { return c.key < t || (c.key == t && c.id <= mid); }) >= cap) hi_id = mid;
        else lo_id = mid + 1;
      }
      for (const Candidate& c : candidates)
        if (c.key < t || (c.key == t && c.id <= hi_id)) nodes.push_back(c.node);
    } else {
      for (const Candidate& c : candidates) nodes.push_back(c.node);
    }
    return nodes;
  }

  struct Local {
    double sj = kInf;     // smallest SJ that depends on the node (corners and centres)
    double kappa = 0.0;   // largest kappa/3 that depends on the node
    bool tangled = false;
  };

  // Calls f(x, lv) for each hex around node v: the hex's points and v's local index in it.
  template <class F>
  void for_each_cell_around(int v, F&& f) const {
    for (int e = topology_.node_offsets[v]; e < topology_.node_offsets[v + 1]; ++e)
      f(mesh::cell_points(mesh_, topology_.node_cells[e]), topology_.node_corners[e]);
  }

  Local local(int v) const {
    Local q;
    for_each_cell_around(v, [&](const Eigen::Matrix<double, 3, 8>& x, int lv) {
      for (int k = 0; k < 8; ++k) {
        if (!depends(k, lv)) continue;
        const Corner c = corner_of(x, k);
        q.sj = std::min(q.sj, c.sj);
        q.kappa = std::max(q.kappa, c.kappa);
        q.tangled |= !(c.kappa < kInf);
      }
      q.sj = std::min(q.sj, centre_sj(x));
    });
    return q;
  }

  // local(v) when a trial position is acceptable (untangled, smallest SJ above `sj_above`, worst
  // kappa/3 at most `kappa_cap`), computed as local() computes it, so the same bits; nothing
  // when it is not. Most trials fail (the last iteration of every visit tries 12 steps in
  // vain), and a failing one is refused at its first corner or centre that decides it (one
  // at or below `sj_above`, one above the cap or tangled: the minimum or the maximum over all
  // of them is then decided too), instead of after measuring every cell around the node.
  std::optional<Local> acceptable(int v, double sj_above, double kappa_cap) const {
    Local q;
    for (int e = topology_.node_offsets[v]; e < topology_.node_offsets[v + 1]; ++e) {
      const Eigen::Matrix<double, 3, 8> x = mesh::cell_points(mesh_, topology_.node_cells[e]);
      const int lv = topology_.node_corners[e];
      for (int k = 0; k < 8; ++k) {
        if (!depends(k, lv)) continue;
        const Corner c = corner_of(x, k);
        if (c.sj <= sj_above || c.kappa > kappa_cap || !(c.kappa < kInf)) return std::nullopt;
        q.sj = std::min(q.sj, c.sj);
        q.kappa = std::max(q.kappa, c.kappa);
      }
      const double centre = centre_sj(x);
      if (centre <= sj_above) return std::nullopt;
      q.sj = std::min(q.sj, centre);
    }
    if (!(q.sj > sj_above) || !(q.kappa <= kappa_cap)) return std::nullopt;  // a tangled corner returned above
    return q;
  }

  // Tangent basis of a sliding node at p (3 columns: the identity, for a free node and for a
  // sliding node off the surface).
  Eigen::Matrix3d tangent_projector(int v, const Eigen::Vector3d& p) const {
    if (!options_.surface || (!off_.empty() && off_[v])) return Eigen::Matrix3d::Identity();
    const NodeKind kind = options_.surface->kind(v);
    if (kind != NodeKind::kSurface && kind != NodeKind::kFeature) return Eigen::Matrix3d::Identity();
    const auto t = options_.surface->tangents(v, p);
    return t * t.transpose();
  }

  Eigen::Vector3d place(int v, const Eigen::Vector3d& p) const {
    if (!off_.empty() && off_[v]) return p;
    return options_.surface ? options_.surface->project(v, p) : p;
  }

  // A node off the surface stays within the limit, or no farther than it was.
  bool near_enough(int v, const Eigen::Vector3d& q, double before) const {
    if (off_.empty() || !off_[v]) return true;
    return options_.surface->distance_to_surface(q) <= std::max(off_limit_, before);
  }

  // Boundary nodes farther than max_displacement from their input position, farthest first,
  // each moved towards the sphere of that radius around it by the largest of 1, 1/2, ..., 1/16
  // of the way that tangles nothing, keeps every SJ around it at least `min_sj` and every
  // kappa/3 at most `worst` (the mesh's, so neither mesh figure gets worse).
  int pull_back(double min_sj, double worst) {
    const Eigen::Matrix3Xd& anchor = *options_.anchor;
    const double radius = options_.max_displacement * options_.surface->diagonal();
    const Distribution* d = options_.distribution.get();
    const auto id = [&](int v) { return d && !d->global_node.empty() ? d->global_node[v] : v; };
    std::vector<std::pair<double, int>> far;  // (-distance, global id)
    for (int v = 0; v < mesh_.num_points(); ++v) {
      if (free_[v] < 0 || options_.surface->kind(v) == NodeKind::kInterior || (d && !d->owned[v])) continue;
      const double dist = (mesh_.points.col(v) - anchor.col(v)).norm();
      if (dist > radius) far.push_back({-dist, id(v)});
    }
    if (d) far = all_far_nodes(*d, far);
    std::sort(far.begin(), far.end());
    int pulled = 0;
    for (const auto& [minus_d, global] : far) {
      // Distributed, the owner decides and the processes holding the node take its new position
      // before the next one (each decision reads the positions the earlier ones left).
      const int v = d ? local_node(*d, global) : global;
      const bool mine = v >= 0 && (!d || d->owned[v]);
      double move[4] = {0.0, 0.0, 0.0, 0.0};  // moved, position
      if (mine) {
        const Eigen::Vector3d p = mesh_.points.col(v), a = anchor.col(v);
        const Eigen::Vector3d target = a + (p - a) * (radius / -minus_d);
        bool moved = false;
        for (double t = 1.0; t >= 1.0 / 16 && !moved; t *= 0.5) {
          mesh_.points.col(v) = p + t * (target - p);
          const Local next = local(v);
          moved = !next.tangled && next.sj >= min_sj && next.kappa <= worst && within_bound(v);
        }
        if (!moved) mesh_.points.col(v) = p;
        move[0] = moved ? 1.0 : 0.0;
        for (int k = 0; k < 3; ++k) move[1 + k] = mesh_.points(k, v);
      }
      if (d) d->group->sum(move, 4);
      if (move[0] == 0.0) continue;
      if (v >= 0) {
        mesh_.points.col(v) = Eigen::Vector3d(move[1], move[2], move[3]);
        off_[v] = 1;
      }
      ++pulled;
    }
    return pulled;
  }

  // Every process's far nodes (its own), as (-distance, global id), on every process.
  static std::vector<std::pair<double, int>> all_far_nodes(const Distribution& d, const std::vector<std::pair<double, int>>& mine) {
    const int ranks = d.group->size(), rank = d.group->rank();
    std::vector<double> counts(ranks, 0.0);
    counts[rank] = static_cast<double>(mine.size());
    d.group->sum(counts.data(), ranks);
    long offset = 0, total = 0;
    for (int r = 0; r < ranks; ++r) {
      if (r < rank) offset += static_cast<long>(counts[r]);
      total += static_cast<long>(counts[r]);
    }
    std::vector<double> all(2 * total, 0.0);
    for (std::size_t i = 0; i < mine.size(); ++i) {
      all[2 * (offset + i)] = mine[i].first;
      all[2 * (offset + i) + 1] = mine[i].second;
    }
    if (total > 0) d.group->sum(all.data(), static_cast<int>(all.size()));
    std::vector<std::pair<double, int>> out(total);
    for (long i = 0; i < total; ++i) out[i] = {all[2 * i], static_cast<int>(all[2 * i + 1])};
    return out;
  }

  // The piece's node of a global id (global_node increases), or -1.
  static int local_node(const Distribution& d, int global) {
    const auto at = std::lower_bound(d.global_node.begin(), d.global_node.end(), global);
    return at != d.global_node.end() && *at == global ? static_cast<int>(at - d.global_node.begin()) : -1;
  }

  // ---- The two-sided bound (SjPolishOptions::max_deviation). ----

  // Every process's values, concatenated in rank order (the single process: its own).
  std::vector<double> gathered(const std::vector<double>& mine) const {
    const Distribution* d = options_.distribution.get();
    if (!d) return mine;
    const int ranks = d->group->size(), rank = d->group->rank();
    std::vector<double> counts(ranks, 0.0);
    counts[rank] = static_cast<double>(mine.size());
    d->group->sum(counts.data(), ranks);
    long offset = 0, total = 0;
    for (int r = 0; r < ranks; ++r) {
      if (r < rank) offset += static_cast<long>(counts[r]);
      total += static_cast<long>(counts[r]);
    }
    std::vector<double> all(total, 0.0);
    std::copy(mine.begin(), mine.end(), all.begin() + offset);
    if (total > 0) d->group->sum(all.data(), static_cast<int>(total));
    return all;
  }

  // The positions of the boundary nodes (boundary_global_ order) in `points`, from their owners.
  Eigen::Matrix3Xd boundary_points(const Eigen::Matrix3Xd& points) const {
    const Distribution* d = options_.distribution.get();
    const int n = static_cast<int>(boundary_global_.size());
    Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, n);
    for (int i = 0; i < n; ++i)
      if (const int v = boundary_local_[i]; v >= 0 && (!d || d->owned[v])) out.col(i) = points.col(v);
    if (d && n > 0) d->group->sum(out.data(), 3 * n);
    return out;
  }

  // Distance from a to quad f (its boundary nodes' positions from `at`), as surface_deviation measures.
  template <class At>
  static double quad_distance(const Eigen::Vector3d& a, const std::array<int, 4>& f, At&& at) {
    return boundary::quad_distance(a, at(f[0]), at(f[1]), at(f[2]), at(f[3]));
  }

  void setup_bound() {
    const Distribution* d = options_.distribution.get();
    const int np = mesh_.num_points(), own = d ? d->own_cells : mesh_.num_cells();
    const auto gid = [&](int v) { return d && !d->global_node.empty() ? d->global_node[v] : v; };
    // The own cells' boundary faces: a face of an own cell is a boundary face of the piece only
    // when it is one of the whole mesh (every cell sharing a node with an own cell is in the piece).
    std::vector<std::array<int, 4>> keys;
    for (auto q : topology_.boundary_faces) {
      std::sort(q.begin(), q.end());
      keys.push_back(q);
    }
    std::sort(keys.begin(), keys.end());
    std::vector<double> mine;
    for (int c = 0; c < own; ++c)
      for (const auto& lf : mesh::kHexFaces) {
        std::array<int, 4> q;
        for (int i = 0; i < 4; ++i) q[i] = mesh_.cells[c][lf[i]];
        std::array<int, 4> key = q;
        std::sort(key.begin(), key.end());
        if (!std::binary_search(keys.begin(), keys.end(), key)) continue;
        for (int v : q) mine.push_back(static_cast<double>(gid(v)));
      }
    const std::vector<double> all = gathered(mine);
    std::vector<std::pair<std::array<int, 4>, std::array<int, 4>>> faces;  // (sorted ids, ids in face order)
    for (std::size_t f = 0; f + 3 < all.size(); f += 4) {
      std::array<int, 4> q;
      for (int i = 0; i < 4; ++i) q[i] = static_cast<int>(all[f + i]);
      std::array<int, 4> key = q;
      std::sort(key.begin(), key.end());
      faces.push_back({key, q});
    }
    std::sort(faces.begin(), faces.end());
    boundary_global_.clear();
    for (const auto& f : faces) boundary_global_.insert(boundary_global_.end(), f.first.begin(), f.first.end());
    std::sort(boundary_global_.begin(), boundary_global_.end());
    boundary_global_.erase(std::unique(boundary_global_.begin(), boundary_global_.end()), boundary_global_.end());
    const auto index = [&](int g) {
      return static_cast<int>(std::lower_bound(boundary_global_.begin(), boundary_global_.end(), g) - boundary_global_.begin());
    };
    faces_.clear();
    for (const auto& f : faces) faces_.push_back({index(f.second[0]), index(f.second[1]), index(f.second[2]), index(f.second[3])});
    const int nb = static_cast<int>(boundary_global_.size()), nf = static_cast<int>(faces_.size());
    boundary_local_.assign(nb, -1);
    for (int i = 0; i < nb; ++i) boundary_local_[i] = d ? local_node(*d, boundary_global_[i]) : boundary_global_[i];
    boundary_input_ = boundary_points(*options_.anchor);
    // The quads around each node this process moves (owned).
    node_face_offsets_.assign(np + 1, 0);
    const auto owned_local = [&](int i) {
      const int v = boundary_local_[i];
      return v >= 0 && (!d || d->owned[v]) ? v : -1;
    };
    for (const auto& f : faces_)
      for (int i : f)
        if (const int v = owned_local(i); v >= 0) ++node_face_offsets_[v + 1];
    for (int v = 0; v < np; ++v) node_face_offsets_[v + 1] += node_face_offsets_[v];
    node_faces_.assign(node_face_offsets_[np], 0);
    std::vector<int> fill(node_face_offsets_.begin(), node_face_offsets_.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int i : faces_[f])
        if (const int v = owned_local(i); v >= 0) node_faces_[fill[v]++] = f;
    const double cap = options_.max_deviation * options_.surface->diagonal();
    node_bound_.assign(np, kInf);
    for (int v = 0; v < np; ++v)
      if (node_face_offsets_[v + 1] > node_face_offsets_[v])
        node_bound_[v] = std::max(cap, options_.surface->distance_to_quads(mesh_.points.col(v)));
    assign_witnesses(true);
  }

  // Each input boundary node watched through its nearest boundary quad (the first time: its
  // bound, max of the cap and that distance; later: the nearer of that quad and the previous
  // one, so the watched distance never exceeds the bound).
  void assign_witnesses(bool first) {
    if (faces_.empty()) return;
    const Eigen::Matrix3Xd x = boundary_points(mesh_.points);
    const int nb = static_cast<int>(boundary_global_.size()), nf = static_cast<int>(faces_.size());
    const auto at = [&](int i) { return Eigen::Vector3d(x.col(i)); };
    const std::vector<int> nearest = boundary::nearest_quads(x, faces_, boundary_input_, threads_, first ? nullptr : &witness_);
    const double cap = options_.max_deviation * options_.surface->diagonal();
    if (first) {
      witness_.assign(nb, 0);
      input_bound_.assign(nb, 0.0);
    }
#pragma omp parallel for schedule(static) num_threads(threads_)
    for (int i = 0; i < nb; ++i) {
      const Eigen::Vector3d a = boundary_input_.col(i);
      const int f = nearest[i];
      const double near = quad_distance(a, faces_[f], at);
      if (first) {
        witness_[i] = f;
        input_bound_[i] = std::max(cap, near);
      } else if (near <= quad_distance(a, faces_[witness_[i]], at)) {
        witness_[i] = f;
      }
    }
    watched_offsets_.assign(nf + 1, 0);
    for (int i = 0; i < nb; ++i) ++watched_offsets_[witness_[i] + 1];
    for (int f = 0; f < nf; ++f) watched_offsets_[f + 1] += watched_offsets_[f];
    watched_.assign(nb, 0);
    std::vector<int> fill(watched_offsets_.begin(), watched_offsets_.end() - 1);
    for (int i = 0; i < nb; ++i) watched_[fill[witness_[i]]++] = i;
  }

  // Node v at its trial position: its own distance to the input's quads within its bound, and
  // the input nodes watched through the quads around it within theirs.
  bool within_bound(int v) const {
    if (node_face_offsets_.empty() || node_face_offsets_[v + 1] == node_face_offsets_[v]) return true;
    const auto at = [&](int i) { return Eigen::Vector3d(mesh_.points.col(boundary_local_[i])); };
    bool ok = options_.surface->distance_to_quads(mesh_.points.col(v)) <= node_bound_[v];
    for (int e = node_face_offsets_[v]; ok && e < node_face_offsets_[v + 1]; ++e) {
      const int f = node_faces_[e];
      for (int w = watched_offsets_[f]; ok && w < watched_offsets_[f + 1]; ++w)
        ok = quad_distance(boundary_input_.col(watched_[w]), faces_[f], at) <= input_bound_[watched_[w]];
    }
    if (!ok) refusals_.fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

  // A sliding node none of whose sliding steps raised the smallest SJ around it tries again off
  // the surface (within off_surface). A corner, which cannot slide, tries only that: the angle
  // between two of its boundary edges bounds the SJ of a hex corner there (sin of it) while it
  // stays, and on a tangled input that angle is the fold's (armadillo_in: a bound of 0.1433 at a
  // hex tangled in the input, 0.226 elsewhere; bench/README.md).
  int improve(int v) {
    const bool corner = options_.surface && options_.surface->kind(v) == NodeKind::kCorner;
    const int accepted = corner && (off_.empty() || !off_[v]) ? 0 : improve_at(v);
    if (accepted > 0 || off_.empty() || off_[v]) return accepted;
    const NodeKind kind = options_.surface->kind(v);
    if (kind != NodeKind::kSurface && kind != NodeKind::kFeature && !corner) return accepted;
    off_[v] = 1;
    const int lifted = improve_at(v);
    if (lifted == 0) off_[v] = 0;
    else ++lifted_;
    return lifted;
  }

  // Directions are compared as unit vectors: an SJ to raise and a kappa/3 near the cap to keep
  // below it weigh alike.
  void add(const Eigen::Vector3d& g) {
    const double n = g.norm();
    if (n > 0.0) gradients_.push_back(g / n);
  }

  // Up to a few ascent steps at node v; returns the number accepted.
  int improve_at(int v) {
    int accepted = 0;
    Local after_step;  // local(v) at the last accepted step's position (where the next iteration starts)
    double shortest = kInf;
    for (int e = topology_.edge_offsets[v]; e < topology_.edge_offsets[v + 1]; ++e)
      shortest = std::min(shortest, (mesh_.points.col(topology_.edge_neighbors[e]) - mesh_.points.col(v)).norm());
    if (!(shortest > 0.0 && shortest < kInf)) return 0;
    double step = 0.1 * shortest;
    for (int iteration = 0; iteration < 6; ++iteration) {
      const Local now = accepted > 0 ? after_step : local(v);
      const Eigen::Vector3d p = mesh_.points.col(v);
      const Eigen::Matrix3d P = tangent_projector(v, p);
      const double distance = off_.empty() || !off_[v] ? 0.0 : options_.surface->distance_to_surface(p);
      // The worst kappa/3 around the node may not rise at all (measured on screw2, swivel2 and
      // armadillo_out: letting it rise to the mesh's worst everywhere gained 0.01-0.04 more min
      // SJ but raised the mean kappa/3 by 0.01-0.09; bench/README.md), except at the nodes that
      // hold the mesh's min SJ (trade_band), which may raise it up to the mesh's worst.
      // With a sliding boundary only interior nodes trade: a boundary node trading kappa for SJ
      // moved the dragon's boundary past the published Hausdorff distance (2.80 % against 2.79 %).
      const bool may_trade = now.sj <= sweep_lowest_ + options_.trade_band &&
                             (!options_.surface || options_.surface->kind(v) == NodeKind::kInterior);
      const double kappa_cap = may_trade ? std::max(now.kappa, sweep_worst_) : now.kappa;
      if (iteration == 0 && !failed_at_.empty()) {
        // A visit is a function of the positions of the nodes of the cells around v, of
        // may_trade and of the cap: one that failed (moved nothing) fails again while none of
        // them changed, so it is not made again (the same result, only sooner).
        if (failed_at_[v] >= 0 && failed_trade_[v] == may_trade && failed_cap_[v] == kappa_cap && !moved_around(v, failed_at_[v])) {
          skipped_.fetch_add(1, std::memory_order_relaxed);
          return 0;
        }
        failed_at_[v] = -1;
      }
      const auto fail = [&] {
        if (iteration == 0 && !failed_at_.empty()) {
          failed_at_[v] = colour_step_;
          failed_trade_[v] = may_trade;
          failed_cap_[v] = kappa_cap;
        }
        return accepted;
      };
      gradients_.clear();
      for_each_cell_around(v, [&](const Eigen::Matrix<double, 3, 8>& x, int lv) {
        for (int k = 0; k < 8; ++k) {
          if (!depends(k, lv)) continue;
          const Corner c = corner_of(x, k);
          if (c.sj <= now.sj + options_.active) add(P * corner_sj_gradient(x, k, lv));
          if (c.kappa >= kKappaNear * kappa_cap) add(-(P * corner_kappa_gradient(x, k, lv)));
        }
      });
      if (gradients_.empty()) return fail();
      const Eigen::Vector3d z = min_norm_point(gradients_);
      const double norm = z.norm();
      if (!(norm > 1e-9)) return fail();  // stationary for the local minimum
      const Eigen::Vector3d direction = z / norm;
      bool moved = false;
      for (int trial = 0; trial < 12 && !moved; ++trial, step *= 0.5) {
        const Eigen::Vector3d q = place(v, p + step * direction);
        if (!near_enough(v, q, distance)) continue;
        mesh_.points.col(v) = q;
        const std::optional<Local> next = acceptable(v, now.sj + kMinGain, kappa_cap);
        if (next && within_bound(v)) {
          moved = true;
          after_step = *next;
        }
      }
      if (!moved) {
        mesh_.points.col(v) = p;
        return fail();
      }
      if (!moved_at_.empty()) moved_at_[v] = colour_step_;
      ++accepted;
      step *= 4.0;  // the loop halved it once past the accepted step
      step = std::min(step, 0.25 * shortest);
    }
    return accepted;
  }

  // Whether a node of a cell around v moved at or after colour step `since`.
  bool moved_around(int v, int since) const {
    for (int e = topology_.node_offsets[v]; e < topology_.node_offsets[v + 1]; ++e)
      for (int u : mesh_.cells[topology_.node_cells[e]])
        if (moved_at_[u] >= since) return true;
    return false;
  }

  mesh::HexMesh& mesh_;
  const SjPolishOptions& options_;
  mesh::HexTopology topology_;
  std::vector<int> free_;
  // Per thread: the nodes of one colour move in parallel.
  static thread_local std::vector<Eigen::Vector3d> gradients_;
  std::vector<std::uint8_t> off_;  // per node: moves in space, not on the surface (off_surface > 0)
  double off_limit_ = 0.0;         // off_surface in the mesh's units
  std::atomic<int> lifted_{0};
  std::atomic<long> skipped_{0};
  mutable std::atomic<long> refusals_{0};
  int threads_ = 1;
  // The two-sided bound (max_deviation): the boundary quads of the whole mesh (those of the own
  // cells of every process, gathered) in the order of their sorted global node ids, each as 4
  // indices into the boundary nodes (global ids increasing); per boundary node its node here (-1:
  // not in this piece) and its input position; per input boundary node its bound and the quad it
  // is watched through; per node of this process, the quads around it and its own bound.
  std::vector<int> boundary_global_, boundary_local_;
  std::vector<std::array<int, 4>> faces_;
  Eigen::Matrix3Xd boundary_input_;
  std::vector<double> input_bound_;
  std::vector<int> witness_, watched_offsets_, watched_;
  std::vector<int> node_face_offsets_, node_faces_;
  std::vector<double> node_bound_;
  // The mesh's min SJ and worst kappa/3 at the start of the current sweep.
  double sweep_lowest_ = 0.0, sweep_worst_ = 0.0;
  // Failed visits remembered (fixed boundary, one process; empty otherwise): colour steps are
  // numbered; per node the step of its last move, and of its last visit that moved nothing
  // (-1: none kept) with that visit's may_trade and kappa cap.
  int colour_step_ = 0;
  std::vector<int> moved_at_, failed_at_;
  std::vector<double> failed_cap_;
  std::vector<std::uint8_t> failed_trade_;
};

thread_local std::vector<Eigen::Vector3d> Polisher::gradients_;

}  // namespace

template <int K>
SjPolishReport polish_scaled_jacobian(mesh::CellMesh<K>& mesh, const SjPolishOptions& options) {
  if constexpr (K == 8) {
    return Polisher(mesh, options).run();
  } else {
    return {};
  }
}

std::string describe(const SjPolishReport& p) {
  char line[200];
  std::snprintf(line, sizeof line, "scaled-Jacobian polish: min SJ %.4g -> %.4g, worst condition %.4g -> %.4g (%ld node moves)",
                p.min_sj_before, p.min_sj_after, p.worst_condition_before, p.worst_condition_after, p.moves);
  return line;
}

template SjPolishReport polish_scaled_jacobian(mesh::CellMesh<8>&, const SjPolishOptions&);
template SjPolishReport polish_scaled_jacobian(mesh::CellMesh<4>&, const SjPolishOptions&);

}  // namespace hexshape::optimizers
