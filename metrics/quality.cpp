#include "metrics/quality.hpp"

#include "mesh/element_geometry.hpp"
#include "metrics/cell_stats.hpp"
#include "metrics/kernel_metric.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace hexshape::metrics {
namespace {

std::atomic<long> passes{0};

// Below this many cells a pass runs on one thread: fork/join costs more than it saves.
constexpr int kParallelCells = 2048;

void finish(ElementQuality& q, double sum_mu, int corners) {
  if (q.tangled) {
    q.worst_condition = q.rms_condition = kInfinity;
    q.shape = 0.0;
    return;
  }
  q.rms_condition = std::sqrt(sum_mu / corners);
  q.shape = corners / sum_mu;
}

}  // namespace

// All eight corners at once on SIMD lanes (cell_stats.hpp): shape = 1 / rms^2 = K / sum_k c_k^2.
ElementQuality hex_quality_soa(const double* x) {
  const CellStats s = cell_stats(corner_terms(hex_corner_matrices(x)));
  ElementQuality q;
  q.scaled_jacobian = s.min_scaled_jacobian;
  if (!(s.worst_condition < kInfinity)) {
    q.tangled = true;
    q.worst_condition = q.rms_condition = kInfinity;
    q.shape = 0.0;
    return q;
  }
  q.worst_condition = s.worst_condition;
  q.rms_condition = s.rms_condition;
  q.shape = 1.0 / (s.rms_condition * s.rms_condition);
  return q;
}

ElementQuality hex_quality(const Eigen::Matrix<double, 3, 8>& x) {
  alignas(64) double soa[24];
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) soa[8 * d + k] = x(d, k);
  return hex_quality_soa(soa);
}

ElementQuality quad_quality(const Eigen::Matrix<double, 3, 4>& x) {
  // Verdict's convention for quads in 3D: edge lengths as they are, the corner area signed
  // along the quad's normal. For planar quads this is the 2x2 corner matrix in the plane.
  ElementQuality q;
  q.scaled_jacobian = 1.0;
  const Eigen::Vector3d n = mesh::quad_normal(x);
  double sum_mu = 0.0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d e1 = x.col(mesh::kQuadCornerNeighbors[k][0]) - x.col(k);
    const Eigen::Vector3d e2 = x.col(mesh::kQuadCornerNeighbors[k][1]) - x.col(k);
    const double area = e1.cross(e2).dot(n);
    const double lengths = e1.norm() * e2.norm();
    q.scaled_jacobian = std::min(q.scaled_jacobian, lengths > 0 ? std::clamp(area / lengths, -1.0, 1.0) : 0.0);
    if (!(area > 0.0)) {
      q.tangled = true;
      continue;
    }
    const double c = (e1.squaredNorm() + e2.squaredNorm()) / (2.0 * area);
    q.worst_condition = std::max(q.worst_condition, c);
    sum_mu += c * c;
  }
  finish(q, sum_mu, 4);
  return q;
}

template <int K>
std::vector<ElementQuality> cell_qualities(const mesh::CellMesh<K>& mesh) {
  passes.fetch_add(1, std::memory_order_relaxed);
  std::vector<ElementQuality> q(mesh.cells.size());
  const int m = mesh.num_cells();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < m; ++c) {
    if constexpr (K == 8) q[c] = hex_quality(mesh::cell_points(mesh, c));
    else q[c] = quad_quality(mesh::cell_points(mesh, c));
  }
  return q;
}

template <int K>
void update_cell_qualities(const Eigen::Matrix3Xd& points, const std::vector<std::array<int, K>>& cells,
                           std::span<const int> which, std::vector<ElementQuality>& qualities, int threads) {
  passes.fetch_add(1, std::memory_order_relaxed);
  const int n = static_cast<int>(which.size());
  const int t = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(static) num_threads(t) if (n >= kParallelCells)
  for (int s = 0; s < n; ++s) {
    const std::array<int, K>& cell = cells[which[s]];
    if constexpr (K == 8) {
      alignas(64) double soa[24];
      for (int k = 0; k < 8; ++k)
        for (int d = 0; d < 3; ++d) soa[8 * d + k] = points(d, cell[k]);
      qualities[which[s]] = hex_quality_soa(soa);
    } else {
      Eigen::Matrix<double, 3, 4> x;
      for (int k = 0; k < 4; ++k) x.col(k) = points.col(cell[k]);
      qualities[which[s]] = quad_quality(x);
    }
  }
}

long assessment_passes() { return passes.load(std::memory_order_relaxed); }

QualitySummary summarize(const std::vector<ElementQuality>& qualities, int nodes) {
  QualitySummary s;
  s.cells = static_cast<int>(qualities.size());
  s.nodes = nodes;
  auto stats = [&](auto value, bool untangled_only) {
    Stats st;
    st.min = kInfinity;
    st.max = -kInfinity;
    double sum = 0.0;
    for (const auto& q : qualities) {
      if (untangled_only && q.tangled) continue;
      const double v = value(q);
      st.min = std::min(st.min, v);
      st.max = std::max(st.max, v);
      sum += v;
      ++st.count;
    }
    if (st.count == 0) st.min = st.max = std::nan("");
    st.mean = st.count ? sum / st.count : std::nan("");
    return st;
  };
  for (const auto& q : qualities) s.tangled += q.tangled;
  s.condition = stats([](const ElementQuality& q) { return q.worst_condition; }, true);
  s.rms_condition = stats([](const ElementQuality& q) { return q.rms_condition; }, true);
  s.shape = stats([](const ElementQuality& q) { return q.shape; }, true);
  s.scaled_jacobian = stats([](const ElementQuality& q) { return q.scaled_jacobian; }, false);
  if (s.tangled > 0 || s.cells == 0) {
    s.objective = kInfinity;
  } else {
    double sum = 0.0;
    for (const auto& q : qualities) sum += 1.0 / q.shape;
    s.objective = sum / s.cells - 1.0;
  }
  const double edges[] = {1.0, 1.1, 1.25, 1.5, 2.0, 3.0, 5.0, 10.0, kInfinity};
  for (std::size_t b = 0; b + 1 < std::size(edges); ++b) s.condition_histogram.push_back({edges[b], edges[b + 1], 0});
  for (const auto& q : qualities) {
    if (q.tangled) continue;
    for (auto& bin : s.condition_histogram)
      if (q.worst_condition < bin.hi) {
        ++bin.count;
        break;
      }
  }
  return s;
}

template <int K>
QualitySummary summarize(const mesh::CellMesh<K>& mesh) {
  return summarize(cell_qualities(mesh), mesh::count_used_nodes(mesh));
}

template <int K>
QualityAssessment assess(const mesh::CellMesh<K>& mesh) {
  QualityAssessment a;
  a.cells = cell_qualities(mesh);
  a.summary = summarize(a.cells, mesh::count_used_nodes(mesh));
  return a;
}

namespace {
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json stats_json(const Stats& s) {
  return {{"min", number(s.min)}, {"mean", number(s.mean)}, {"max", number(s.max)}, {"count", s.count}};
}
}  // namespace

nlohmann::json to_json(const QualitySummary& s) {
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& b : s.condition_histogram) hist.push_back({{"lo", b.lo}, {"hi", number(b.hi)}, {"count", b.count}});
  return {{"cells", s.cells},
          {"nodes", s.nodes},
          {"tangled", s.tangled},
          {"condition", stats_json(s.condition)},
          {"rms_condition", stats_json(s.rms_condition)},
          {"shape", stats_json(s.shape)},
          {"scaled_jacobian", stats_json(s.scaled_jacobian)},
          {"objective", number(s.objective)},
          {"histogram", hist}};
}

std::vector<mesh::Field> quality_fields(const std::vector<ElementQuality>& qualities) {
  std::vector<mesh::Field> fields(4);
  fields[0].name = "shape";
  fields[1].name = "condition";
  fields[2].name = "scaled_jacobian";
  fields[3].name = "tangled";
  for (auto& f : fields) f.values.reserve(qualities.size());
  for (const auto& q : qualities) {
    fields[0].values.push_back(q.shape);
    fields[1].values.push_back(q.tangled ? -1.0 : q.worst_condition);
    fields[2].values.push_back(q.scaled_jacobian);
    fields[3].values.push_back(q.tangled ? 1.0 : 0.0);
  }
  return fields;
}

template std::vector<ElementQuality> cell_qualities(const mesh::CellMesh<8>&);
template std::vector<ElementQuality> cell_qualities(const mesh::CellMesh<4>&);
template QualitySummary summarize(const mesh::CellMesh<8>&);
template QualitySummary summarize(const mesh::CellMesh<4>&);
template QualityAssessment assess(const mesh::CellMesh<8>&);
template QualityAssessment assess(const mesh::CellMesh<4>&);
template void update_cell_qualities<8>(const Eigen::Matrix3Xd&, const std::vector<std::array<int, 8>>&, std::span<const int>,
                                    std::vector<ElementQuality>&, int);
template void update_cell_qualities<4>(const Eigen::Matrix3Xd&, const std::vector<std::array<int, 4>>&, std::span<const int>,
                                    std::vector<ElementQuality>&, int);

}  // namespace hexshape::metrics

namespace hexshape::metrics {

CellStats hex_stats_soa(const double* x) { return cell_stats(corner_terms(hex_corner_matrices(x))); }

}  // namespace hexshape::metrics
