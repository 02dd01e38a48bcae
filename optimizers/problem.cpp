#include "optimizers/problem.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "metrics/quality.hpp"
#include "metrics/registry.hpp"
#include "optimizers/cell_coordinates.hpp"
#include "optimizers/culling.hpp"
#include "optimizers/node_gradient.hpp"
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

template <int K>
class CellProblem final : public Problem {
 public:
  CellProblem(const mesh::CellMesh<K>& mesh, const std::string& metric_name, const ProblemOptions& options,
              const std::vector<metrics::ElementQuality>* qualities)
      : cells_(mesh.cells), topology_(mesh::build_topology(mesh)) {
    options_ = options;
    if (!(options.p >= 1.0)) throw InputError("p must be >= 1 (it bounds kappa/n, which is >= 1)");
    if (!(options.fd_step > 0.0)) throw InputError("numerical gradient step must be positive");
    metric_ = metrics::make_metric(metric_name);
    floor_ = options.floor.value_or(metric_->default_floor(options.p).value_or(0.0));
    if (!(floor_ >= 0.0)) throw InputError("floor must be >= 0");
    threads_ = options.threads > 0 ? options.threads : omp_get_max_threads();
    points_ = mesh.points;

    // Qualities of every cell at the start: culling, the tangle check, the statistics of the
    // cells that never move, and the assessment at the initial point.
    assessment_.cells = qualities ? *qualities : metrics::cell_qualities(mesh);
    if (assessment_.cells.size() != mesh.cells.size()) throw std::logic_error("make_problem: qualities of another mesh");
    const std::vector<metrics::ElementQuality>& q = assessment_.cells;
    used_nodes_ = mesh::count_used_nodes(mesh);
    const int m = mesh.num_cells();
    ActiveSet set = cull(mesh, topology_, q, options);
    free_ = std::move(set.free);
    active_ = std::move(set.active_cells);
    int tangled_movable = 0;
    std::vector<std::uint8_t> in_e(m, 0);
    for (int c : active_) {
      in_e[c] = 1;
      tangled_movable += q[c].tangled;
    }
    for (int c = 0; c < m; ++c)
      if (!in_e[c]) fixed_quality_.add(q[c], options.p, options.measure);
    if (tangled_movable > 0)
      throw InputError("the mesh has " + std::to_string(tangled_movable) +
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
    if (free_.size() > 0) {
      double sum = 0.0;
      for (double h : shortest_edge_) sum += h;
      typical_edge_ = sum / free_.size();
    }

    if constexpr (K == 4)
      for (int c : active_) reference_normals_.push_back(mesh::quad_normal(mesh::cell_points(mesh, c)));
    cell_grad_.resize(active_.size() * 3 * K);
    block_sums_.resize((active_.size() + kBlock - 1) / kBlock);
    block_quality_.resize(block_sums_.size());
    cached_x_.reserve(3 * free_.size());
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
      neighbourhood_ = make_node_neighbourhood<K>(cells_, topology_, points_, free_, node_map_, active_, reference_normals_,
                                               options_.measure, threads_);
    return *neighbourhood_;
  }

 protected:
  double evaluate(const double* x, double* g, metrics::Power power) override {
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
        const double c =
            flipped(s, xc) ? kInf
                           : contribution(xc, g ? cell_grad_.data() + 3 * K * s : nullptr, power, g ? &stats : nullptr);
        if (!(c < kInf)) {
          ++tangled;
          break;
        }
        if (g) acc.add(stats, options_.p, options_.measure);
        sum += c;
      }
      block_sums_[b] = sum;
      block_quality_[b] = acc;
    }
    // Statistics come with gradient evaluations (the points optimizers accept), not with every
    // line-search trial.
    if (g) cached_quality_valid_ = false;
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

  // Central differences of the local sum around each node (the other cells do not change), so
  // one gradient costs 6 local sums per free node instead of 6 global evaluations.
  void numerical_gradient(const double* x, double* g, metrics::Power power) override {
    sync(x);
    cached_sync_x_ = x;
    const int nf = free_.size();
    const double scale = active_.empty() ? 0.0 : 1.0 / static_cast<double>(active_.size());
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
    return cached_quality_valid_ && std::equal(cached_x_.begin(), cached_x_.end(), x) ? &cached_quality_ : nullptr;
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

  // The statistics of assessment_.cells: the cells outside E (fixed_quality_), then E in blocks.
  // A quad flipped against its starting normal counts as tangled here (the optimizers must not
  // accept it) while its cell quality stays the metrics' own, as `hexshape quality` reports it.
  IterateQuality accumulate_active() const {
    const int t = static_cast<int>(active_.size());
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

  void sync(const double* x) { node_map_.place(x, free_, points_, threads_, free_.size() >= kParallelBlocks * kBlock); }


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
  double contribution(const double* xc, double* grad, metrics::Power power,
                      metrics::CellStats* stats = nullptr) const {
    const bool corner_floor = options_.measure == ElementMeasure::kWorstCorner;
    // In RMS mode the power applies to the floored element value, so the corners are summed plain.
    const metrics::Power corner_power = corner_floor ? power : metrics::Power{};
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

  double max_distortion(const double* x) const override {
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
  double shifted_local_sum(int i, int d, double h, metrics::Power power) const {
    double sum = 0.0;
    alignas(64) double xc[3 * K];
    const Eigen::Vector3d shifted = node_map_.shifted_position(i, cached_sync_x_, d, h);
    for (int a = around_offsets_[i]; a < around_offsets_[i + 1]; ++a) {
      gather(around_[a].cell, xc);
      for (int e = 0; e < 3; ++e) xc[at<K>(around_[a].corner, e)] = shifted[e];
      const double c = flipped(around_[a].slot, xc) ? kInf : contribution(xc, nullptr, power);
      if (!(c < kInf)) return kInf;
      sum += c;
    }
    return sum;
  }

  std::vector<std::array<int, K>> cells_;
  mesh::Topology<K> topology_;
  int threads_ = 1;
  std::vector<int> active_;
  std::vector<int> gather_offsets_, gather_;
  std::vector<int> around_offsets_;
  std::vector<Around> around_;
  std::vector<double> shortest_edge_;
  std::vector<Eigen::Vector3d> reference_normals_;  // quads: each active cell's starting normal
  std::vector<double> cell_grad_;
  std::vector<double> block_sums_;
  std::vector<QualityAccumulator> block_quality_;
  QualityAccumulator fixed_quality_;
  // The quality at the last feasible evaluated point, so monitors need no extra pass.
  std::vector<double> cached_x_;
  IterateQuality cached_quality_;
  bool cached_quality_valid_ = false;
  const double* cached_sync_x_ = nullptr;  // the x of numerical_gradient's shifts
  std::vector<std::uint8_t> flipped_;  // quads: per cell of E, flipped at the assessed x
  mutable std::unique_ptr<NodeNeighbourhood> neighbourhood_;  // built when first asked for
};

}  // namespace

Problem::~Problem() = default;

double Problem::value(const double* x, metrics::Power power) {
  ++evaluations_;
  return evaluate(x, nullptr, power);
}

double Problem::value_and_gradient(const double* x, double* g, metrics::Power power) {
  ++evaluations_;
  ++gradient_evaluations_;
  if (options_.gradient == GradientMode::kAnalytic) return evaluate(x, g, power);
  const double f = evaluate(x, nullptr, power);
  if (f < std::numeric_limits<double>::infinity()) numerical_gradient(x, g, power);
  return f;
}

IterateQuality Problem::quality(const double* x) {
  if (const IterateQuality* fused = fused_quality(x)) return *fused;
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

IterateQuality Problem::assessed_quality(const double* x) {
  assess_at(x);
  return assessed_quality_;
}

void Problem::assess_at(const double* x) {
  if (assessed_ && std::equal(assessed_x_.begin(), assessed_x_.end(), x)) return;
  assess(x);
  mark_assessed(x);
}

void Problem::mark_assessed(const double* x) {
  assessed_x_.assign(x, x + num_variables());
  assessed_ = true;
  summary_valid_ = false;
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
                                      const std::vector<metrics::ElementQuality>* qualities) {
  return std::make_unique<CellProblem<K>>(mesh, metric, options, qualities);
}

template std::unique_ptr<Problem> make_problem(const mesh::CellMesh<8>&, const std::string&, const ProblemOptions&,
                                               const std::vector<metrics::ElementQuality>*);
template std::unique_ptr<Problem> make_problem(const mesh::CellMesh<4>&, const std::string&, const ProblemOptions&,
                                               const std::vector<metrics::ElementQuality>*);

}  // namespace hexshape::optimizers
