#include "optimizers/problem.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "metrics/quality.hpp"
#include "metrics/registry.hpp"
#include "optimizers/culling.hpp"
#include "optimizers/node_gradient.hpp"

#include <Eigen/Geometry>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sums are taken over fixed blocks of cells so that the result does not depend on the number
// of threads.
constexpr int kBlock = 256;
// Below this many blocks a loop runs on one thread: fork/join costs more than it saves.
constexpr int kParallelBlocks = 8;

// Where coordinate d of corner k sits in a cell's coordinate buffer: hexes use the metrics'
// structure-of-arrays layout (all x, then all y, then all z), quads node by node. Gradients
// are node by node for both.
template <int K>
constexpr int at(int k, int d) {
  return K == 8 ? 8 * d + k : 3 * k + d;
}

template <int K>
Eigen::Matrix<double, 3, K> as_matrix(const double* xc) {
  Eigen::Matrix<double, 3, K> m;
  for (int k = 0; k < K; ++k)
    for (int d = 0; d < 3; ++d) m(d, k) = xc[at<K>(k, d)];
  return m;
}

template <int K>
metrics::ElementQuality quality_of(const double* xc) {
  if constexpr (K == 8) return metrics::hex_quality_soa(xc);
  else return metrics::quad_quality(as_matrix<4>(xc));
}

// Statistics over a set of cells, combinable in a fixed order.
struct QualityAccumulator {
  double max_worst = 0, max_rms = 0, sum_worst = 0, sum_rms = 0;
  double min_sj = kInf;
  int untangled = 0, tangled = 0, above = 0;

  void add(double worst, double rms, double sj, double p, ElementMeasure m) {
    min_sj = std::min(min_sj, sj);
    if (!(worst < kInf)) {
      ++tangled;
      ++above;
      return;
    }
    ++untangled;
    max_worst = std::max(max_worst, worst);
    max_rms = std::max(max_rms, rms);
    sum_worst += worst;
    sum_rms += rms;
    above += (m == ElementMeasure::kWorstCorner ? worst : rms) >= p;
  }
  void add(const metrics::ElementQuality& q, double p, ElementMeasure m) {
    add(q.tangled ? kInf : q.worst_condition, q.rms_condition, q.scaled_jacobian, p, m);
  }
  void add(const metrics::CellStats& c, double p, ElementMeasure m) {
    add(c.worst_condition, c.rms_condition, c.min_scaled_jacobian, p, m);
  }
  void add(const QualityAccumulator& o) {
    max_worst = std::max(max_worst, o.max_worst);
    max_rms = std::max(max_rms, o.max_rms);
    sum_worst += o.sum_worst;
    sum_rms += o.sum_rms;
    min_sj = std::min(min_sj, o.min_sj);
    untangled += o.untangled;
    tangled += o.tangled;
    above += o.above;
  }
};

// Distributed (distribution.hpp): the free nodes are those this process owns (its culling is right
// for them, all their cells being in the piece); E holds the own cells with a free node anywhere
// (each non-owned node's status comes from its owner in one exchange) and the ghost cells around
// an own free node, which the gradient needs.
template <int K>
ActiveSet restrict_to_owned(const mesh::CellMesh<K>& mesh, const ActiveSet& set, const Distribution& d, bool cull) {
  const int np = mesh.num_points();
  ActiveSet out;
  out.free.index.assign(np, -1);
  Eigen::Matrix3Xd free_anywhere = Eigen::Matrix3Xd::Zero(3, np);
  for (int v : set.free.nodes)
    if (d.owned[v]) {
      out.free.index[v] = out.free.size();
      out.free.nodes.push_back(v);
      free_anywhere(0, v) = 1.0;
    }
  d.group->exchange(free_anywhere);
  for (int c = 0; c < mesh.num_cells(); ++c) {
    const auto& cell = mesh.cells[c];
    const bool in_e =
        c < d.own_cells ? !cull || std::any_of(cell.begin(), cell.end(), [&](int v) { return free_anywhere(0, v) != 0.0; })
                        : std::any_of(cell.begin(), cell.end(), [&](int v) { return out.free.index[v] >= 0; });
    if (in_e) out.active_cells.push_back(c);
  }
  return out;
}

template <int K>
class CellProblem final : public Problem {
 public:
  CellProblem(const mesh::CellMesh<K>& mesh, const std::string& metric_name, const ProblemOptions& options)
      : cells_(mesh.cells), topology_(mesh::build_topology(mesh)) {
    options_ = options;
    if (!(options.p >= 1.0)) throw InputError("p must be >= 1 (it bounds kappa/n, which is >= 1)");
    if (!(options.fd_step > 0.0)) throw InputError("numerical gradient step must be positive");
    metric_ = metrics::make_metric(metric_name);
    floor_ = options.floor.value_or(metric_->default_floor(options.p).value_or(0.0));
    if (!(floor_ >= 0.0)) throw InputError("floor must be >= 0");
    threads_ = options.threads > 0 ? options.threads : omp_get_max_threads();
    points_ = mesh.points;

    // Qualities of every cell at the start: culling, the tangle check, and the statistics of
    // the cells that never move.
    const std::vector<metrics::ElementQuality> q = metrics::cell_qualities(mesh);
    const int m = mesh.num_cells();
    ActiveSet set = cull(mesh, topology_, q, options);
    const Distribution* distribution = options.distribution.get();
    if (distribution) {
      if (options.surface) throw InputError("boundary slide: not available in a distributed run (use --boundary fixed)");
      set = restrict_to_owned(mesh, set, *distribution, options.cull);
    }
    free_ = std::move(set.free);
    active_ = std::move(set.active_cells);
    // Own cells come first in a piece, so the own cells of E are its first own_active_ slots.
    const int own_cells = distribution ? distribution->own_cells : m;
    own_active_ = static_cast<int>(std::lower_bound(active_.begin(), active_.end(), own_cells) - active_.begin());
    double tangled_movable = 0;
    std::vector<std::uint8_t> in_e(m, 0);
    for (int s = 0; s < static_cast<int>(active_.size()); ++s) {
      in_e[active_[s]] = 1;
      if (s < own_active_) tangled_movable += q[active_[s]].tangled;
    }
    for (int c = 0; c < own_cells; ++c)
      if (!in_e[c]) fixed_quality_.add(q[c], options.p, options.measure);
    double counts[2] = {tangled_movable, static_cast<double>(own_active_)};
    reduction().sum(counts, 2);
    tangled_movable = counts[0];
    normalizer_ = counts[1];
    total_active_cells_ = static_cast<long>(normalizer_);
    if (tangled_movable > 0)
      throw InputError("the mesh has " + std::to_string(static_cast<long>(tangled_movable)) +
                       " tangled elements that the optimizer would move; untangle it first");

    x0_.resize(3 * free_.size());
    for (int i = 0; i < free_.size(); ++i) x0_.segment<3>(3 * i) = points_.col(free_.nodes[i]);
    node_map_ = NodeMap(options.surface, free_);

    // Gather lists: free node -> (active slot, corner); free node -> touched cells around it.
    std::vector<int> slot_of(m, -1);
    for (int s = 0; s < static_cast<int>(active_.size()); ++s) slot_of[active_[s]] = s;
    gather_offsets_.assign(free_.size() + 1, 0);
    around_offsets_.assign(free_.size() + 1, 0);
    around_.reserve(topology_.node_cells.size());
    gather_.reserve(topology_.node_cells.size());
    for (int i = 0; i < free_.size(); ++i) {
      const int v = free_.nodes[i];
      for (int e = topology_.node_offsets[v]; e < topology_.node_offsets[v + 1]; ++e) {
        const int c = topology_.node_cells[e];
        around_.push_back({c, slot_of[c], topology_.node_corners[e]});
        gather_.push_back(slot_of[c] * K + topology_.node_corners[e]);
      }
      gather_offsets_[i + 1] = static_cast<int>(gather_.size());
      around_offsets_[i + 1] = static_cast<int>(around_.size());
    }

    // Shortest edge at each free node, for the finite-difference step.
    shortest_edge_.assign(free_.size(), kInf);
    for (int i = 0; i < free_.size(); ++i) {
      const int v = free_.nodes[i];
      for (int e = topology_.edge_offsets[v]; e < topology_.edge_offsets[v + 1]; ++e)
        shortest_edge_[i] = std::min(shortest_edge_[i], (points_.col(topology_.edge_neighbors[e]) - points_.col(v)).norm());
    }
    double edges[2] = {0.0, static_cast<double>(free_.size())};
    for (double h : shortest_edge_) edges[0] += h;
    reduction().sum(edges, 2);
    if (edges[1] > 0) typical_edge_ = edges[0] / edges[1];
    total_variables_ = 3 * static_cast<long>(edges[1]);

    if constexpr (K == 4)
      for (int c : active_) reference_normals_.push_back(mesh::quad_normal(mesh::cell_points(mesh, c)));
    cell_grad_.resize(active_.size() * 3 * K);
    block_sums_.resize((active_.size() + kBlock - 1) / kBlock);
    block_quality_.resize(block_sums_.size());
    cached_x_.reserve(3 * free_.size());
    quality_blocks_.resize((active_.size() + kBlock - 1) / kBlock);
  }

  int num_cells() const override { return static_cast<int>(cells_.size()); }
  int num_active_cells() const override { return static_cast<int>(active_.size()); }
  int corners_per_cell() const override { return K; }
  const std::vector<int>& active_cells() const override { return active_; }

  std::span<const int> edge_neighbors(int i) const override {
    const int v = free_.nodes[i];
    return {topology_.edge_neighbors.data() + topology_.edge_offsets[v],
            static_cast<std::size_t>(topology_.edge_offsets[v + 1] - topology_.edge_offsets[v])};
  }

  double local_worst_condition(int i, const double* x) const override {
    double worst = 0.0;
    alignas(64) double xc[3 * K];
    for (int a = around_offsets_[i]; a < around_offsets_[i + 1]; ++a) {
      gather_at(around_[a].cell, x, xc);
      const metrics::ElementQuality q = quality_of<K>(xc);
      if (q.tangled || flipped(around_[a].slot, xc)) return kInf;
      worst = std::max(worst, element_condition(q, options_.measure));
    }
    return worst;
  }

  double local_value(int i, const double* x) const override {
    double sum = 0.0;
    alignas(64) double xc[3 * K];
    for (int a = around_offsets_[i]; a < around_offsets_[i + 1]; ++a) {
      gather_at(around_[a].cell, x, xc);
      const double c = flipped(around_[a].slot, xc) ? kInf : contribution(xc, nullptr);
      if (!(c < kInf)) return kInf;
      sum += c;
    }
    return sum;
  }

 protected:
  double evaluate(const double* x, double* g) override {
    sync(x);
    const int n = static_cast<int>(active_.size());
    const int blocks = static_cast<int>(block_sums_.size());
    int tangled = 0;
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(+ : tangled) if (blocks >= kParallelBlocks)
    for (int b = 0; b < blocks; ++b) {
      alignas(64) double xc[3 * K];
      double sum = 0.0;
      QualityAccumulator acc;
      const int end = std::min(n, (b + 1) * kBlock);
      for (int s = b * kBlock; s < end; ++s) {
        gather(active_[s], xc);
        metrics::CellStats stats;
        const double c = flipped(s, xc) ? kInf
                                         : contribution(xc, g ? cell_grad_.data() + 3 * K * s : nullptr, g ? &stats : nullptr);
        if (!(c < kInf)) {
          ++tangled;
          break;
        }
        if (s >= own_active_) continue;  // a ghost cell: its owner counts it
        if (g) acc.add(stats, options_.p, options_.measure);
        sum += c;
      }
      block_sums_[b] = sum;
      block_quality_[b] = acc;
    }
    // Statistics come with gradient evaluations (the points optimizers accept), not with every
    // line-search trial.
    if (g) cached_quality_valid_ = false;
    if (options_.distribution) return finish_distributed(x, g, tangled > 0);
    if (tangled > 0) return kInf;
    if (g) {
      QualityAccumulator all = fixed_quality_;
      for (const auto& q : block_quality_) all.add(q);
      cached_quality_ = finish_quality(all);
      cached_x_.assign(x, x + num_variables());
      cached_quality_valid_ = true;
    }
    if (n == 0) return 0.0;
    double total = 0.0;
    for (double s : block_sums_) total += s;
    if (g) {
      gather_node_gradients(gather_offsets_, gather_, cell_grad_.data(), 1.0 / n, threads_,
                            free_.size() >= kParallelBlocks * kBlock, g);
      node_map_.project_gradient(g);
    }
    return total / n - 1.0;
  }

  // The global F (one reduction; two more for the statistics with a gradient), reached by every
  // process in the same evaluation: +infinity on one process is +infinity on all.
  double finish_distributed(const double* x, double* g, bool tangled) {
    double sums[6] = {0.0};
    for (double s : block_sums_) sums[0] += s;
    if (tangled) sums[0] = kInf;
    QualityAccumulator all = fixed_quality_;
    if (g) {
      for (const auto& q : block_quality_) all.add(q);
      reduce(all, sums);
    } else {
      reduction().sum(sums, 1);
    }
    if (!(sums[0] < kInf)) return kInf;
    if (g) {
      cached_quality_ = finish_quality(all);
      cached_x_.assign(x, x + num_variables());
      cached_quality_valid_ = true;
      gather_node_gradients(gather_offsets_, gather_, cell_grad_.data(), normalizer_ > 0 ? 1.0 / normalizer_ : 0.0,
                            threads_, free_.size() >= kParallelBlocks * kBlock, g);
      node_map_.project_gradient(g);
    }
    return normalizer_ > 0 ? sums[0] / normalizer_ - 1.0 : 0.0;
  }

  // The statistics over all processes: sums[0] carries another value to add (F) in the same reduction.
  void reduce(QualityAccumulator& a, double* sums) const {
    sums[1] = a.sum_worst;
    sums[2] = a.sum_rms;
    sums[3] = a.untangled;
    sums[4] = a.tangled;
    sums[5] = a.above;
    reduction().sum(sums, 6);
    double maxima[3] = {a.max_worst, a.max_rms, -a.min_sj};
    reduction().max(maxima, 3);
    a.sum_worst = sums[1];
    a.sum_rms = sums[2];
    a.untangled = static_cast<int>(sums[3]);
    a.tangled = static_cast<int>(sums[4]);
    a.above = static_cast<int>(sums[5]);
    a.max_worst = maxima[0];
    a.max_rms = maxima[1];
    a.min_sj = -maxima[2];
  }

  // Central differences of the local sum around each node (the other cells do not change), so
  // one gradient costs 6 local sums per free node instead of 6 global evaluations.
  void numerical_gradient(const double* x, double* g) override {
    sync(x);
    cached_sync_x_ = x;
    const int nf = free_.size();
    const double scale = normalizer_ > 0 ? 1.0 / normalizer_ : 0.0;
#pragma omp parallel for schedule(static) num_threads(threads_) if (nf >= kParallelBlocks * kBlock / 8)
    for (int i = 0; i < nf; ++i) {
      for (int d = 0; d < 3; ++d) {
        const double h = options_.fd_step * shortest_edge_[i];
        const double plus = shifted_local_sum(i, d, h);
        const double minus = shifted_local_sum(i, d, -h);
        double derivative;
        if (plus < kInf && minus < kInf) {
          derivative = (plus - minus) / (2 * h);
        } else {
          const double centre = shifted_local_sum(i, d, 0.0);
          derivative = plus < kInf ? (plus - centre) / h : minus < kInf ? (centre - minus) / h : 0.0;
        }
        g[3 * i + d] = derivative * scale;
      }
    }
  }

  IterateQuality compute_quality(const double* x) override {
    bool cached = cached_quality_valid_ && std::equal(cached_x_.begin(), cached_x_.end(), x);
    if (options_.distribution) {
      // Every process must take the same branch (the other one reduces).
      double missed = cached ? 0.0 : 1.0;
      reduction().max(&missed, 1);
      cached = missed == 0.0;
    }
    if (cached) return cached_quality_;
    sync(x);
    const int t = own_active_;
    const int blocks = static_cast<int>(quality_blocks_.size());
#pragma omp parallel for schedule(static) num_threads(threads_) if (blocks >= kParallelBlocks)
    for (int b = 0; b < blocks; ++b) {
      QualityAccumulator acc;
      alignas(64) double xc[3 * K];
      const int end = std::min(t, (b + 1) * kBlock);
      for (int s = b * kBlock; s < end; ++s) {
        gather(active_[s], xc);
        metrics::ElementQuality q = quality_of<K>(xc);
        if (flipped(s, xc)) q.tangled = true;
        acc.add(q, options_.p, options_.measure);
      }
      quality_blocks_[b] = acc;
    }
    QualityAccumulator all = fixed_quality_;
    for (const auto& b : quality_blocks_) all.add(b);
    if (options_.distribution) {
      double sums[6] = {0.0};
      reduce(all, sums);
    }
    return finish_quality(all);
  }

  IterateQuality finish_quality(const QualityAccumulator& all) const {
    IterateQuality q;
    const bool worst = options_.measure == ElementMeasure::kWorstCorner;
    q.max_worst_corner = all.tangled ? kInf : all.max_worst;
    q.max_rms_corner = all.tangled ? kInf : all.max_rms;
    q.mean_worst_corner = all.untangled ? all.sum_worst / all.untangled : 0.0;
    q.mean_rms_corner = all.untangled ? all.sum_rms / all.untangled : 0.0;
    q.max_condition = worst ? q.max_worst_corner : q.max_rms_corner;
    q.mean_condition = worst ? q.mean_worst_corner : q.mean_rms_corner;
    q.min_scaled_jacobian = all.min_sj;
    q.tangled = all.tangled;
    q.above_target = all.above;
    return q;
  }

 private:
  struct Around {
    int cell;
    int slot;  // position in active_
    std::uint8_t corner;
  };

  // The positions at x; distributed, the halo exchange brings the nodes other processes own.
  void sync(const double* x) {
    node_map_.place(x, free_, points_, threads_, free_.size() >= kParallelBlocks * kBlock);
    if (options_.distribution) options_.distribution->group->exchange(points_);
  }


  void gather(int cell, double* xc) const {
    for (int k = 0; k < K; ++k) {
      const double* p = points_.col(cells_[cell][k]).data();
      xc[at<K>(k, 0)] = p[0];
      xc[at<K>(k, 1)] = p[1];
      xc[at<K>(k, 2)] = p[2];
    }
  }

  void gather_at(int cell, const double* x, double* xc) const {
    for (int k = 0; k < K; ++k) {
      const int v = cells_[cell][k];
      const int i = free_.index[v];
      const Eigen::Vector3d p = i >= 0 ? node_map_.position(i, x) : Eigen::Vector3d(points_.col(v));
      xc[at<K>(k, 0)] = p[0];
      xc[at<K>(k, 1)] = p[1];
      xc[at<K>(k, 2)] = p[2];
    }
  }

  // Quads are measured in their own plane, where a quad mirrored as a whole looks as good as
  // the original; against its starting normal every corner area of such a quad is negative.
  bool flipped(int slot, const double* xc) const {
    if constexpr (K == 4) {
      const Eigen::Matrix<double, 3, 4> m = as_matrix<4>(xc);
      const Eigen::Vector3d& n = reference_normals_[slot];
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d e1 = m.col(mesh::kQuadCornerNeighbors[k][0]) - m.col(k);
        const Eigen::Vector3d e2 = m.col(mesh::kQuadCornerNeighbors[k][1]) - m.col(k);
        if (!(e1.cross(e2).dot(n) > 0.0)) return true;
      }
    }
    (void)slot;
    (void)xc;
    return false;
  }

  // c_n for one cell's coordinates; with `grad`, d c_n / d x_cell. +infinity when tangled.
  double contribution(const double* xc, double* grad, metrics::CellStats* stats = nullptr) const {
    const bool corner_floor = options_.measure == ElementMeasure::kWorstCorner;
    // In RMS mode the power applies to the floored element value, so the corners are summed plain.
    const metrics::Power corner_power = corner_floor ? power_ : metrics::Power{};
    const metrics::ElementObjective element(*metric_, corner_floor ? floor_ : 0.0, corner_power);
    double sum;
    if constexpr (K == 8) {
      sum = element.hex_soa(xc, grad, stats);
    } else {
      sum = element.quad(xc, grad);
      if (stats) *stats = stats_of(xc);
    }
    if (!(sum < kInf)) return kInf;
    double c = sum / K;
    double factor = 1.0 / K;
    if (!corner_floor) {
      if (c <= floor_) {
        c = floor_;
        factor = 0.0;
      }
      if (power_.exponent != 1.0 || power_.scale != 1.0) {
        const double powered = std::pow(c / power_.scale, power_.exponent);
        factor *= power_.exponent * powered / c;
        c = powered;
      }
    }
    if (grad)
      for (int j = 0; j < 3 * K; ++j) grad[j] *= factor;
    return c;
  }

  std::vector<int> free_nodes_of_cells_above(const double* x, double threshold) const override {
    if (options_.distribution)
      throw InputError("node-by-node smoothing (smart Laplace, worst-cg's presmoothing) is not available in a distributed run");
    const int n = static_cast<int>(active_.size());
    std::vector<std::uint8_t> bad(n, 0);
#pragma omp parallel for schedule(static) num_threads(threads_) if (n >= kParallelBlocks * kBlock)
    for (int s = 0; s < n; ++s) {
      alignas(64) double xc[3 * K];
      gather_at(active_[s], x, xc);
      const metrics::CellStats c = stats_of(xc);
      const double condition = options_.measure == ElementMeasure::kWorstCorner ? c.worst_condition : c.rms_condition;
      bad[s] = !(condition < threshold) || flipped(s, xc);
    }
    std::vector<std::uint8_t> marked(free_.size(), 0);
    for (int s = 0; s < n; ++s)
      if (bad[s])
        for (int v : cells_[active_[s]])
          if (free_.index[v] >= 0) marked[free_.index[v]] = 1;
    std::vector<int> nodes;
    for (int i = 0; i < free_.size(); ++i)
      if (marked[i]) nodes.push_back(i);
    return nodes;
  }

  double max_distortion(const double* x) const override {
    if (options_.distribution) {
      // The nodes other processes own are read from points_, which must be at x.
      const_cast<CellProblem*>(this)->sync(x);
      return reduction().max_of(local_max_distortion(x));
    }
    return local_max_distortion(x);
  }

  double local_max_distortion(const double* x) const {
    double worst = 0.0;
    alignas(64) double xc[3 * K];
    const metrics::ElementObjective element(*metric_, 0.0);
    for (int c : active_) {
      gather_at(c, x, xc);
      if constexpr (K == 8) {
        worst = std::max(worst, element.hex_max_corner_soa(xc));
      } else {
        worst = std::max(worst, element.quad_max_corner(xc));
      }
    }
    return worst;
  }

  static metrics::CellStats stats_of(const double* xc) {
    if constexpr (K == 8) {
      return metrics::hex_stats_soa(xc);
    } else {
      const metrics::ElementQuality q = quality_of<4>(xc);
      return {q.tangled ? kInf : q.worst_condition, q.tangled ? kInf : q.rms_condition, q.scaled_jacobian};
    }
  }

  // The local sum around free node i with its coordinate d moved by h (points_ in sync with x).
  double shifted_local_sum(int i, int d, double h) const {
    double sum = 0.0;
    alignas(64) double xc[3 * K];
    const Eigen::Vector3d shifted = node_map_.shifted_position(i, cached_sync_x_, d, h);
    for (int a = around_offsets_[i]; a < around_offsets_[i + 1]; ++a) {
      gather(around_[a].cell, xc);
      for (int e = 0; e < 3; ++e) xc[at<K>(around_[a].corner, e)] = shifted[e];
      const double c = flipped(around_[a].slot, xc) ? kInf : contribution(xc, nullptr);
      if (!(c < kInf)) return kInf;
      sum += c;
    }
    return sum;
  }

  std::vector<std::array<int, K>> cells_;
  mesh::Topology<K> topology_;
  int threads_ = 1;
  std::vector<int> active_;
  int own_active_ = 0;     // the first own_active_ cells of E are summed (all but a piece's ghosts)
  double normalizer_ = 0;  // N = |E| over all processes
  std::vector<int> gather_offsets_, gather_;
  std::vector<int> around_offsets_;
  std::vector<Around> around_;
  std::vector<double> shortest_edge_;
  std::vector<Eigen::Vector3d> reference_normals_;  // quads: each active cell's starting normal
  std::vector<double> cell_grad_;
  std::vector<double> block_sums_;
  std::vector<QualityAccumulator> quality_blocks_;
  std::vector<QualityAccumulator> block_quality_;
  QualityAccumulator fixed_quality_;
  // The quality at the last feasible evaluated point, so monitors need no extra pass.
  std::vector<double> cached_x_;
  IterateQuality cached_quality_;
  bool cached_quality_valid_ = false;
  const double* cached_sync_x_ = nullptr;  // the x of numerical_gradient's shifts
};

}  // namespace

double Problem::value(const double* x) {
  ++evaluations_;
  return evaluate(x, nullptr);
}

double Problem::value_and_gradient(const double* x, double* g) {
  ++evaluations_;
  ++gradient_evaluations_;
  if (options_.gradient == GradientMode::kAnalytic) return evaluate(x, g);
  const double f = evaluate(x, nullptr);
  if (f < std::numeric_limits<double>::infinity()) numerical_gradient(x, g);
  return f;
}

IterateQuality Problem::quality(const double* x) { return compute_quality(x); }

Eigen::Vector3d Problem::position(int node, const double* x) const {
  const int i = free_.index[node];
  return i >= 0 ? node_map_.position(i, x) : Eigen::Vector3d(points_.col(node));
}

Eigen::Matrix3Xd Problem::points_at(const double* x) const {
  Eigen::Matrix3Xd p = points_;
  for (int i = 0; i < free_.size(); ++i) p.col(free_.nodes[i]) = node_map_.position(i, x);
  return p;
}

std::string to_string(ElementMeasure m) { return m == ElementMeasure::kWorstCorner ? "worst" : "rms"; }

ElementMeasure parse_element_measure(const std::string& text) {
  if (text == "worst") return ElementMeasure::kWorstCorner;
  if (text == "rms") return ElementMeasure::kRmsCorner;
  throw InputError("element measure: expected 'worst' or 'rms', got '" + text + "'");
}

std::string to_string(GradientMode m) { return m == GradientMode::kAnalytic ? "analytic" : "numerical"; }

GradientMode parse_gradient_mode(const std::string& text) {
  if (text == "analytic") return GradientMode::kAnalytic;
  if (text == "numerical") return GradientMode::kNumerical;
  throw InputError("gradient: expected 'analytic' or 'numerical', got '" + text + "'");
}

template <int K>
std::unique_ptr<Problem> make_problem(const mesh::CellMesh<K>& mesh, const std::string& metric,
                                      const ProblemOptions& options) {
  return std::make_unique<CellProblem<K>>(mesh, metric, options);
}

template std::unique_ptr<Problem> make_problem(const mesh::CellMesh<8>&, const std::string&, const ProblemOptions&);
template std::unique_ptr<Problem> make_problem(const mesh::CellMesh<4>&, const std::string&, const ProblemOptions&);

}  // namespace hexshape::optimizers
