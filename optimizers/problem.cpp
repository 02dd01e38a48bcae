#include "optimizers/problem.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "metrics/quality.hpp"
#include "metrics/registry.hpp"
#include "optimizers/cell_coordinates.hpp"
#include "optimizers/culling.hpp"
#include "optimizers/node_neighbourhood.hpp"

#include <Eigen/Geometry>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sums are taken over fixed blocks of cells so that the result does not depend on the number
// of threads.
constexpr int kBlock = 256;
// Below this many blocks a loop runs on one thread: fork/join costs more than it saves.
constexpr int kParallelBlocks = 8;
// Cells per chunk of the gradient (a multiple of kBlock): its buffer is 12.6 MB for hexes instead of 24 doubles
// per cell of the mesh; chunks are large because each costs two barriers (slow when a thread is descheduled:
// 16 384 cells were 1.7x slower under load, 65 536 as fast as 131 072 and 12.6 MB less at the peak).
constexpr int kChunk = 256 * kBlock;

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
  for (int v : set.free.nodes)
    if (d.owned[v]) {
      out.free.index[v] = out.free.size();
      out.free.nodes.push_back(v);
    }
  const std::vector<std::uint8_t> free_anywhere = movable_anywhere(d, set.free.nodes, np);
  for (int c = 0; c < mesh.num_cells(); ++c) {
    const auto& cell = mesh.cells[c];
    const bool in_e =
        c < d.own_cells ? !cull || std::any_of(cell.begin(), cell.end(), [&](int v) { return free_anywhere[v] != 0; })
                        : std::any_of(cell.begin(), cell.end(), [&](int v) { return out.free.index[v] >= 0; });
    if (in_e) out.active_cells.push_back(c);
  }
  return out;
}

template <int K>
class CellProblem final : public Problem, private CellMeasure {
 public:
  CellProblem(const mesh::CellMesh<K>& mesh, const std::string& metric_name, const ProblemOptions& options,
              std::optional<std::vector<metrics::ElementQuality>> qualities)
      : cells_(mesh.cells), topology_(mesh::build_topology(mesh)) {
    options_ = options;
    if (!(options.p >= 1.0)) throw InputError("p must be >= 1 (it bounds kappa/n, which is >= 1)");
    if (!(options.fd_step > 0.0)) throw InputError("numerical gradient step must be positive");
    metric_ = metrics::make_metric(metric_name);
    floor_ = options.floor.value_or(metric_->default_floor(options.p).value_or(0.0));
    if (!(floor_ >= 0.0)) throw InputError("floor must be >= 0");
    threads_ = options.threads > 0 ? options.threads : omp_get_max_threads();
    colours_ = options.colours ? options.colours : std::make_shared<NodeColourCache>();
    points_ = mesh.points;

    // Qualities of every cell at the start: culling, the tangle check, the statistics of the
    // cells that never move, and the assessment at the initial point (kept: assessment()).
    assessment_.cells = qualities ? std::move(*qualities) : metrics::cell_qualities(mesh);
    if (assessment_.cells.size() != mesh.cells.size()) throw std::logic_error("make_problem: qualities of another mesh");
    const std::vector<metrics::ElementQuality>& q = assessment_.cells;
    used_nodes_ = mesh::count_used_nodes(mesh);
    const int m = mesh.num_cells();
    // With initial targets culling sees each cell's condition against its own target (the
    // targets are made again below for the active cells only, so no cell's is stored twice).
    const bool initial_targets = options.target_matrix == metrics::TargetKind::kInitial;
    std::vector<metrics::ElementQuality> q_target;
    if (initial_targets) {
      q_target = q;
#pragma omp parallel for schedule(static) num_threads(threads_) if (m >= kParallelBlocks * kBlock)
      for (int c = 0; c < m; ++c) {
        if (q[c].tangled) continue;
        alignas(64) double xc[3 * K];
        gather(c, xc);
        const metrics::TargetCondition t = condition_against(initial_target(xc), xc);
        q_target[c].worst_condition = t.worst;
        q_target[c].rms_condition = t.rms;
      }
    }
    ActiveSet set = cull(mesh, topology_, initial_targets ? q_target : q, options);
    const Distribution* distribution = options.distribution.get();
    if (distribution) {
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
    // Freed before the problem's own arrays are made, which lowers the peak memory (the cell
    // qualities stay: they are the assessment at the initial point).
    std::vector<std::uint8_t>().swap(in_e);

    if (initial_targets) {
      targets_.resize(active_.size());
#pragma omp parallel for schedule(static) num_threads(threads_) if (active_.size() >= kParallelBlocks * kBlock)
      for (std::size_t s = 0; s < active_.size(); ++s) {
        alignas(64) double xc[3 * K];
        gather(active_[s], xc);
        targets_[s] = initial_target(xc);
      }
    }
    x0_.resize(3 * free_.size());
    for (int i = 0; i < free_.size(); ++i) x0_.segment<3>(3 * i) = points_.col(free_.nodes[i]);
    node_map_ = NodeMap(options.surface, free_);

    // Gather lists: free node -> (active slot, corner).
    std::vector<int> slot_of(m, -1);
    for (int s = 0; s < static_cast<int>(active_.size()); ++s) slot_of[active_[s]] = s;
    gather_offsets_.assign(free_.size() + 1, 0);
    std::size_t incidences = 0;
    for (int v : free_.nodes) incidences += topology_.node_offsets[v + 1] - topology_.node_offsets[v];
    gather_.reserve(incidences);
    for (int i = 0; i < free_.size(); ++i) {
      const int v = free_.nodes[i];
      for (int e = topology_.node_offsets[v]; e < topology_.node_offsets[v + 1]; ++e) {
        const int c = topology_.node_cells[e];
        gather_.push_back(slot_of[c] * K + topology_.node_corners[e]);
      }
      gather_offsets_[i + 1] = static_cast<int>(gather_.size());
    }
    // Past this point only the edge lists of the topology are used.
    std::vector<int>().swap(topology_.node_offsets);
    std::vector<int>().swap(topology_.node_cells);
    std::vector<std::uint8_t>().swap(topology_.node_corners);
    std::vector<typename mesh::Topology<K>::Face>().swap(topology_.boundary_faces);
    std::vector<std::uint8_t>().swap(topology_.boundary_node);
    std::vector<int>().swap(slot_of);

    // Shortest edge at each free node, for the finite-difference step.
    shortest_edge_.assign(free_.size(), kInf);
    for (int i = 0; i < free_.size(); ++i) {
      const int v = free_.nodes[i];
      for (int e = topology_.edge_offsets[v]; e < topology_.edge_offsets[v + 1]; ++e)
        shortest_edge_[i] = std::min(shortest_edge_[i], (points_.col(topology_.edge_neighbors[e]) - points_.col(v)).norm());
    }
    double edges[2];
    {
      ExactSum exact[2];
      for (double h : shortest_edge_) exact[0].add(h);
      exact[1].add(static_cast<double>(free_.size()));
      reduction().sum_exact(exact, 2, edges);
    }
    if (edges[1] > 0) typical_edge_ = edges[0] / edges[1];
    total_variables_ = 3 * static_cast<long>(edges[1]);
    // Only the numerical gradient's steps need them past this point.
    if (options.gradient == GradientMode::kAnalytic) std::vector<double>().swap(shortest_edge_);

    if constexpr (K == 4)
      for (int c : active_) reference_normals_.push_back(mesh::quad_normal(mesh::cell_points(mesh, c)));
    cell_grad_.resize(std::min<std::size_t>(active_.size(), kChunk) * 3 * K);
    // The free nodes each chunk of kChunk cells touches, increasing (a node's cells are in
    // increasing slot order, so its chunks are too).
    chunk_node_offsets_.assign((active_.size() + kChunk - 1) / kChunk + 1, 0);
    for (int i = 0; i < free_.size(); ++i) {
      int previous = -1;
      for (int e = gather_offsets_[i]; e < gather_offsets_[i + 1]; ++e)
        if (const int ch = gather_[e] / K / kChunk; ch != previous) {
          ++chunk_node_offsets_[ch + 1];
          previous = ch;
        }
    }
    for (std::size_t ch = 1; ch < chunk_node_offsets_.size(); ++ch) chunk_node_offsets_[ch] += chunk_node_offsets_[ch - 1];
    chunk_nodes_.resize(chunk_node_offsets_.back());
    {
      std::vector<int> fill(chunk_node_offsets_.begin(), chunk_node_offsets_.end() - 1);
      for (int i = 0; i < free_.size(); ++i) {
        int previous = -1;
        for (int e = gather_offsets_[i]; e < gather_offsets_[i + 1]; ++e)
          if (const int ch = gather_[e] / K / kChunk; ch != previous) {
            chunk_nodes_[fill[ch]++] = i;
            previous = ch;
          }
      }
    }
    cursor_.resize(free_.size());
    if (distribution) order_gradients_globally(*distribution);
    block_sums_.resize((active_.size() + kBlock - 1) / kBlock);
    block_quality_.resize(block_sums_.size());
    if constexpr (K == 4) flipped_.assign(active_.size(), 0);  // each quad against its own start
    assessed_quality_ = accumulate_active();
    mark_assessed(x0_.data());
  }

  int num_cells() const override { return static_cast<int>(cells_.size()); }
  int num_active_cells() const override { return static_cast<int>(active_.size()); }
  int corners_per_cell() const override { return K; }
  const std::vector<int>& active_cells() const override { return active_; }

  const NodeNeighbourhood& neighbourhood() const override {
    if (!neighbourhood_)
      neighbourhood_ = make_node_neighbourhood<K>(cells_, topology_, points_, free_, node_map_, active_, gather_offsets_,
                                                  gather_, *this, threads_);
    return *neighbourhood_;
  }

  const NodeColours& node_colours() const override {
    return colours_->colours<K>(cells_, static_cast<int>(points_.cols()), options_.distribution.get());
  }

  void exchange_positions(const double* x) override {
    if (options_.distribution) sync(x);
  }

 protected:
  double evaluate(const double* x, double* g, metrics::Power power) override {
    sync(x);
    const int n = static_cast<int>(active_.size());
    const int blocks = static_cast<int>(block_sums_.size());
    // Statistics come with gradient evaluations (the points optimizers accept), not with every
    // line-search trial.
    if (g) fused_at_held_ = false;
    // Distributed, every process goes on to the reductions even when it met a tangled cell, so
    // that all make the same calls.
    const bool distributed = options_.distribution != nullptr;
    int tangled = 0;
    if (g) {
      // The cells' gradients go through a buffer of kChunk cells at a time, gathered to the nodes
      // after each chunk: each node adds its cells' terms in increasing cell order, chunk after
      // chunk, which is the order (and so the rounding) of one gather over all cells, with a
      // buffer that stays in cache instead of 24 doubles per cell of the mesh.
      std::fill(g, g + num_variables(), 0.0);
      std::copy(gather_offsets_.begin(), gather_offsets_.end() - 1, cursor_.begin());
      const int chunks = static_cast<int>(chunk_node_offsets_.size()) - 1;
      for (int ch = 0; ch < chunks && tangled == 0; ++ch) {
        const int b0 = ch * (kChunk / kBlock), b1 = std::min(blocks, (ch + 1) * (kChunk / kBlock));
        tangled += cell_blocks(b0, b1, n, true, power);
        if (tangled == 0) gather_chunk(ch, g);
      }
      if (tangled == 0) add_deferred(g);
    } else {
      tangled = cell_blocks(0, blocks, n, false, power);
    }
    if (distributed) return finish_distributed(x, g, tangled > 0);
    if (tangled > 0) return kInf;
    if (g) {
      QualityAccumulator all = fixed_quality_;
      for (const auto& q : block_quality_) all.add(q);
      cached_quality_ = finish_quality(all);
      hold(x);
      fused_at_held_ = true;
    }
    if (n == 0) return 0.0;
    const double total = cell_sum().value();
    if (g) {
      const double scale = 1.0 / n;
      const int nv = num_variables();
#pragma omp parallel for schedule(static) num_threads(threads_) if (free_.size() >= kParallelBlocks * kBlock)
      for (int v = 0; v < nv; ++v) g[v] *= scale;
      node_map_.project_gradient(g);
    }
    return total / n - 1.0;
  }

  // Blocks [b0, b1) of the cells of E: their sums (and with `gradient`, statistics and the
  // cells' gradients into the chunk buffer, which starts at block b0). Returns the number of
  // blocks that met a tangled cell.
  int cell_blocks(int b0, int b1, int n, bool gradient, metrics::Power power) {
    int tangled = 0;
    const int s0 = b0 * kBlock;
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(+ : tangled) if (b1 - b0 >= kParallelBlocks)
    for (int b = b0; b < b1; ++b) {
      alignas(64) double xc[3 * K];
      ExactSum& sum = block_sums_[b];
      sum = ExactSum();
      QualityAccumulator acc;
      const int end = std::min(n, (b + 1) * kBlock);
      for (int s = b * kBlock; s < end; ++s) {
        gather(active_[s], xc);
        metrics::CellStats stats;
        const double c = flipped(s, xc) ? kInf
                                         : contribution(s, xc, gradient ? cell_grad_.data() + 3 * K * (s - s0) : nullptr,
                                                        power, gradient ? &stats : nullptr);
        if (!(c < kInf)) {
          ++tangled;
          break;
        }
        if (s >= own_active_) continue;  // a ghost cell: its owner counts it
        if (gradient) acc.add(stats, options_.p, options_.measure);
        sum.add(c);
      }
      sum.normalize();
      block_quality_[b] = acc;
    }
    return tangled;
  }

  // Adds the gradient terms of chunk ch's cells (in the buffer) to the free nodes they touch.
  void gather_chunk(int ch, double* g) {
    const int s0 = ch * kChunk, s1 = s0 + kChunk;
    const int first = chunk_node_offsets_[ch], last = chunk_node_offsets_[ch + 1];
    const int* __restrict nodes = chunk_nodes_.data();
    const int* __restrict at = gather_.data();
    const int* __restrict end = gather_offsets_.data() + 1;
    int* __restrict cursor = cursor_.data();
    const double* __restrict buffer = cell_grad_.data() - static_cast<std::ptrdiff_t>(3) * K * s0;
#pragma omp parallel for schedule(static) num_threads(threads_) if (last - first >= kParallelBlocks * kBlock)
    for (int t = first; t < last; ++t) {
      const int i = nodes[t];
      int e = cursor[i];
      if (!deferred_start_.empty() && deferred_start_[i] >= 0) {
        // Kept until every chunk is done, then added in the whole mesh's cell order (add_deferred).
        for (; e < end[i] && at[e] < s1 * K; ++e) {
          const double* ge = buffer + 3 * static_cast<std::ptrdiff_t>(at[e]);
          double* to = deferred_values_.data() + 3 * static_cast<std::ptrdiff_t>(deferred_slot_[e]);
          to[0] = ge[0];
          to[1] = ge[1];
          to[2] = ge[2];
        }
        cursor[i] = e;
        continue;
      }
      double gx = g[3 * i], gy = g[3 * i + 1], gz = g[3 * i + 2];
      for (; e < end[i] && at[e] < s1 * K; ++e) {
        const double* ge = buffer + 3 * static_cast<std::ptrdiff_t>(at[e]);
        gx += ge[0];
        gy += ge[1];
        gz += ge[2];
      }
      cursor[i] = e;
      g[3 * i] = gx;
      g[3 * i + 1] = gy;
      g[3 * i + 2] = gz;
    }
  }

  // Distributed: a node's gradient must add its cells' terms in the order one process adds them
  // (increasing global cell id) to give its bits; a piece lists its own cells, then its ghosts, so
  // for the nodes whose cells are not in increasing global order there (some near the ghost
  // layer) the terms are kept per incidence and added at the end of the evaluation.
  void order_gradients_globally(const Distribution& d) {
    deferred_start_.assign(free_.size(), -1);
    deferred_slot_.assign(gather_.size(), -1);
    int kept = 0;
    std::vector<std::pair<int, int>> order;
    for (int i = 0; i < free_.size(); ++i) {
      const int b = gather_offsets_[i], e = gather_offsets_[i + 1];
      order.clear();
      for (int a = b; a < e; ++a) order.emplace_back(d.global_cell[active_[gather_[a] / K]], a);
      if (std::is_sorted(order.begin(), order.end())) continue;
      std::sort(order.begin(), order.end());
      deferred_start_[i] = kept;
      for (int r = 0; r < e - b; ++r) deferred_slot_[order[r].second] = kept + r;
      kept += e - b;
    }
    if (kept == 0) {
      std::vector<int>().swap(deferred_start_);
      std::vector<int>().swap(deferred_slot_);
      return;
    }
    deferred_nodes_.clear();
    for (int i = 0; i < free_.size(); ++i)
      if (deferred_start_[i] >= 0) deferred_nodes_.push_back(i);
    deferred_values_.assign(3 * static_cast<std::size_t>(kept), 0.0);
  }

  void add_deferred(double* g) const {
    for (int i : deferred_nodes_) {
      const int count = gather_offsets_[i + 1] - gather_offsets_[i];
      const double* v = deferred_values_.data() + 3 * static_cast<std::ptrdiff_t>(deferred_start_[i]);
      double gx = 0.0, gy = 0.0, gz = 0.0;
      for (int r = 0; r < count; ++r) {
        gx += v[3 * r];
        gy += v[3 * r + 1];
        gz += v[3 * r + 2];
      }
      g[3 * i] = gx;
      g[3 * i + 1] = gy;
      g[3 * i + 2] = gz;
    }
  }

  // The global F (one reduction; two more for the statistics with a gradient), reached by every
  // process in the same evaluation: +infinity on one process is +infinity on all.
  double finish_distributed(const double* x, double* g, bool tangled) {
    double sums[6] = {0.0};
    ExactSum f = cell_sum();
    if (tangled) f.add(kInf);
    QualityAccumulator all = fixed_quality_;
    if (g) {
      for (const auto& q : block_quality_) all.add(q);
      reduce(all, sums, &f);
    } else {
      reduction().sum_exact(&f, 1, sums);
    }
    if (!(sums[0] < kInf)) return kInf;
    if (g) {
      cached_quality_ = finish_quality(all);
      hold(x);
      fused_at_held_ = true;
      const double scale = normalizer_ > 0 ? 1.0 / normalizer_ : 0.0;
      const int nv = num_variables();
#pragma omp parallel for schedule(static) num_threads(threads_) if (free_.size() >= kParallelBlocks * kBlock)
      for (int v = 0; v < nv; ++v) g[v] *= scale;
      node_map_.project_gradient(g);
    }
    return normalizer_ > 0 ? sums[0] / normalizer_ - 1.0 : 0.0;
  }

  // The sum of the own cells' terms of the last cell_blocks (the blocks are normalized).
  ExactSum cell_sum() const {
    ExactSum total;
    for (const ExactSum& b : block_sums_) total.add_normalized(b);
    return total;
  }

  // The statistics over all processes, in one reduction of exact sums: with `f`, F's sum too
  // (into sums[0]).
  void reduce(QualityAccumulator& a, double* sums, ExactSum* f = nullptr) const {
    ExactSum exact[6];
    if (f) exact[0] = *f;
    const double values[5] = {a.sum_worst, a.sum_rms, static_cast<double>(a.untangled), static_cast<double>(a.tangled),
                              static_cast<double>(a.above)};
    for (int k = 0; k < 5; ++k) exact[k + 1].add(values[k]);
    reduction().sum_exact(exact, 6, sums);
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
  void numerical_gradient(const double* x, double* g, metrics::Power power) override {
    sync(x);
    cached_sync_x_ = x;
    const int nf = free_.size();
    const double scale = normalizer_ > 0 ? 1.0 / normalizer_ : 0.0;
#pragma omp parallel for schedule(static) num_threads(threads_) if (nf >= kParallelBlocks * kBlock / 8)
    for (int i = 0; i < nf; ++i) {
      for (int d = 0; d < 3; ++d) {
        const double h = options_.fd_step * shortest_edge_[i];
        const double plus = shifted_local_sum(i, d, h, power);
        const double minus = shifted_local_sum(i, d, -h, power);
        double derivative;
        if (plus < kInf && minus < kInf) {
          derivative = (plus - minus) / (2 * h);
        } else {
          const double centre = shifted_local_sum(i, d, 0.0, power);
          derivative = plus < kInf ? (plus - centre) / h : minus < kInf ? (centre - minus) / h : 0.0;
        }
        g[3 * i + d] = derivative * scale;
      }
    }
  }

  const IterateQuality* fused_quality(const double* x) const override {
    return fused_at_held_ && holds(x) ? &cached_quality_ : nullptr;
  }

  void assess(const double* x) override {
    sync(x);
    metrics::update_cell_qualities<K>(points_, cells_, active_, assessment_.cells, threads_);
    if constexpr (K == 4) {
      alignas(64) double xc[3 * K];
      for (int s = 0; s < static_cast<int>(active_.size()); ++s) {
        gather(active_[s], xc);
        flipped_[s] = flipped(s, xc);
      }
    }
    assessed_quality_ = accumulate_active();
  }

  // The statistics of assessment_.cells: the cells outside E (fixed_quality_), then E in blocks
  // (a piece's ghost cells left to their owners; distributed, over all processes). A quad
  // flipped against its starting normal counts as tangled here (the optimizers must not accept
  // it) while its cell quality stays the metrics' own, as `hexshape quality` reports it.
  IterateQuality accumulate_active() const {
    const int t = own_active_;
    QualityAccumulator all = fixed_quality_;
    for (int b = 0; b * kBlock < t; ++b) {
      QualityAccumulator acc;
      const int end = std::min(t, (b + 1) * kBlock);
      for (int s = b * kBlock; s < end; ++s) {
        metrics::ElementQuality q = assessment_.cells[active_[s]];
        if (K == 4 && flipped_[s]) q.tangled = true;
        acc.add(q, options_.p, options_.measure);
      }
      all.add(acc);
    }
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

  // Against the quad's starting normal (cell_coordinates.hpp).
  bool flipped(int slot, const double* xc) const {
    if constexpr (K == 4) return quad_flipped(xc, reference_normals_[slot]);
    (void)slot;
    (void)xc;
    return false;
  }

  // c_n for one cell's coordinates; with `grad`, d c_n / d x_cell. +infinity when tangled.
  double contribution(int slot, const double* xc, double* grad, metrics::Power power,
                      metrics::CellStats* stats = nullptr) const {
    const bool corner_floor = options_.measure == ElementMeasure::kWorstCorner;
    // In RMS mode the power applies to the floored element value, so the corners are summed plain.
    const metrics::Power corner_power = corner_floor ? power : metrics::Power{};
    const metrics::ElementObjective element(*metric_, corner_floor ? floor_ : 0.0, corner_power);
    const Target* target = targets_.empty() ? nullptr : &targets_[slot];
    double sum;
    if constexpr (K == 8) {
      sum = element.hex_soa(xc, grad, stats, target);
    } else {
      sum = element.quad(xc, grad, target);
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
      if (power.exponent != 1.0 || power.scale != 1.0) {
        const double powered = std::pow(c / power.scale, power.exponent);
        factor *= power.exponent * powered / c;
        c = powered;
      }
    }
    if (grad)
      for (int j = 0; j < 3 * K; ++j) grad[j] *= factor;
    return c;
  }

  // CellMeasure, for the node-by-node view: the element condition by the problem's measure
  // (against the cell's target with initial targets) and c_n, +infinity when tangled or flipped.
  double condition(int slot, const double* xc) const override {
    if (flipped(slot, xc)) return kInf;
    if (!targets_.empty()) return target_condition(slot, xc);
    const metrics::ElementQuality q = quality_of<K>(xc);
    return q.tangled ? kInf : element_condition(q, options_.measure);
  }
  double contribution(int slot, const double* xc, metrics::Power power) const override {
    return flipped(slot, xc) ? kInf : contribution(slot, xc, nullptr, power);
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
    for (int s = 0; s < static_cast<int>(active_.size()); ++s) {
      gather_at(active_[s], x, xc);
      const Target* target = targets_.empty() ? nullptr : &targets_[s];
      if constexpr (K == 8) {
        worst = std::max(worst, element.hex_max_corner_soa(xc, target));
      } else {
        worst = std::max(worst, element.quad_max_corner(xc, target));
      }
    }
    return worst;
  }

  // The element condition against the cell's target (by the problem's measure; +infinity when
  // tangled): what the node-local methods compare with initial targets.
  double target_condition(int slot, const double* xc) const {
    const metrics::TargetCondition t = condition_against(targets_[slot], xc);
    return options_.measure == ElementMeasure::kWorstCorner ? t.worst : t.rms;
  }

  using Target = std::conditional_t<K == 8, metrics::HexTarget, metrics::QuadTarget>;

  static Target initial_target(const double* xc) {
    if constexpr (K == 8) return metrics::initial_hex_target_soa(xc);
    else return metrics::initial_quad_target(xc);
  }
  static metrics::TargetCondition condition_against(const Target& target, const double* xc) {
    if constexpr (K == 8) return metrics::hex_target_condition_soa(xc, target);
    else return metrics::quad_target_condition(xc, target);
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
  double shifted_local_sum(int i, int d, double h, metrics::Power power) const {
    double sum = 0.0;
    alignas(64) double xc[3 * K];
    const Eigen::Vector3d shifted = node_map_.shifted_position(i, cached_sync_x_, d, h);
    for (int a = gather_offsets_[i]; a < gather_offsets_[i + 1]; ++a) {
      const int slot = gather_[a] / K, corner = gather_[a] % K;
      gather(active_[slot], xc);
      for (int e = 0; e < 3; ++e) xc[at<K>(corner, e)] = shifted[e];
      const double c = flipped(slot, xc) ? kInf : contribution(slot, xc, nullptr, power);
      if (!(c < kInf)) return kInf;
      sum += c;
    }
    return sum;
  }

  std::vector<std::array<int, K>> cells_;
  // Initial targets: W^-1 per corner of each active cell (8 x 9 doubles per hex); empty: ideal.
  std::vector<Target> targets_;
  mesh::Topology<K> topology_;
  int threads_ = 1;
  std::vector<int> active_;
  int own_active_ = 0;     // the first own_active_ cells of E are summed (all but a piece's ghosts)
  double normalizer_ = 0;  // N = |E| over all processes
  std::vector<int> gather_offsets_, gather_;
  std::vector<double> shortest_edge_;
  std::vector<Eigen::Vector3d> reference_normals_;  // quads: each active cell's starting normal
  std::vector<double> cell_grad_;  // the gradients of one chunk of cells
  std::vector<int> chunk_node_offsets_, chunk_nodes_, cursor_;
  // Distributed: per free node the first of its kept terms (-1: added as they come), per
  // incidence its place among them (the node's cells in global order), the nodes, the terms.
  std::vector<int> deferred_start_, deferred_slot_, deferred_nodes_;
  std::vector<double> deferred_values_;
  std::vector<ExactSum> block_sums_;  // F's terms per block of kBlock slots (own cells only)
  std::vector<QualityAccumulator> block_quality_;
  QualityAccumulator fixed_quality_;
  // The quality at the last feasible gradient evaluation (at held_x_ while fused_at_held_), so
  // monitors need no extra pass.
  IterateQuality cached_quality_;
  const double* cached_sync_x_ = nullptr;  // the x of numerical_gradient's shifts
  std::vector<std::uint8_t> flipped_;  // quads: per cell of E, flipped at the assessed x
  mutable std::unique_ptr<NodeNeighbourhood> neighbourhood_;  // built when first asked for
  std::shared_ptr<NodeColourCache> colours_;                  // options_.colours, or the problem's own
};

}  // namespace

Problem::~Problem() = default;

double Problem::value(const double* x, metrics::Power power) {
  ++evaluations_;
  return evaluate(x, nullptr, power);
}

double Problem::value_and_gradient(const double* x, double* g, metrics::Power power) {
  // A process owning no free node has an empty gradient, whose data() may be null, and evaluate()
  // reads a null g as "the value only": it would skip the statistics' reductions the others make.
  double nothing = 0.0;
  if (!g && num_variables() == 0) g = &nothing;
  ++evaluations_;
  ++gradient_evaluations_;
  if (options_.gradient == GradientMode::kAnalytic) return evaluate(x, g, power);
  const double f = evaluate(x, nullptr, power);
  if (f < std::numeric_limits<double>::infinity()) numerical_gradient(x, g, power);
  return f;
}

IterateQuality Problem::quality(const double* x) {
  const IterateQuality* fused = fused_quality(x);
  if (options_.distribution) {
    // Every process must take the same branch (assessing reduces).
    double missed = fused ? 0.0 : 1.0;
    reduction().max(&missed, 1);
    if (missed != 0.0) fused = nullptr;
  }
  if (fused) return *fused;
  assess_at(x);
  return assessed_quality_;
}

const metrics::QualityAssessment& Problem::assessment(const double* x) {
  assess_at(x);
  if (!summary_valid_) {
    assessment_.summary = metrics::summarize(assessment_.cells, used_nodes_);
    summary_valid_ = true;
  }
  return assessment_;
}

metrics::QualityAssessment Problem::release_assessment(const double* x) {
  assessment(x);
  assessed_ = false;
  return std::move(assessment_);
}

IterateQuality Problem::assessed_quality(const double* x) {
  assess_at(x);
  return assessed_quality_;
}

void Problem::assess_at(const double* x) {
  bool current = assessed_ && (assessed_at_start_ ? std::equal(x0_.data(), x0_.data() + num_variables(), x)
                                                  : assessed_at_held_ && holds(x));
  if (options_.distribution) {
    // Every process must take the same branch (assessing reduces).
    double stale = current ? 0.0 : 1.0;
    reduction().max(&stale, 1);
    current = stale == 0.0;
  }
  if (current) return;
  assess(x);
  mark_assessed(x);
}

void Problem::mark_assessed(const double* x) {
  // At the start point x0_ is the copy.
  assessed_at_start_ = x == x0_.data();
  if (!assessed_at_start_) {
    hold(x);
    assessed_at_held_ = true;
  }
  assessed_ = true;
  summary_valid_ = false;
}

bool Problem::holds(const double* x) const {
  return static_cast<int>(held_x_.size()) == num_variables() && std::equal(held_x_.begin(), held_x_.end(), x);
}

void Problem::hold(const double* x) {
  if (holds(x)) return;
  held_x_.assign(x, x + num_variables());
  fused_at_held_ = assessed_at_held_ = false;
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
                                      const ProblemOptions& options,
                                      std::optional<std::vector<metrics::ElementQuality>> qualities) {
  return std::make_unique<CellProblem<K>>(mesh, metric, options, std::move(qualities));
}

template std::unique_ptr<Problem> make_problem(const mesh::CellMesh<8>&, const std::string&, const ProblemOptions&,
                                               std::optional<std::vector<metrics::ElementQuality>>);
template std::unique_ptr<Problem> make_problem(const mesh::CellMesh<4>&, const std::string&, const ProblemOptions&,
                                               std::optional<std::vector<metrics::ElementQuality>>);

}  // namespace hexshape::optimizers
