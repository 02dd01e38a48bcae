#include "metrics/quality.hpp"

#include "mesh/element_geometry.hpp"
#include "metrics/cell_stats.hpp"
#include "metrics/kernel_metric.hpp"

#include <algorithm>
#include <cmath>

namespace hexshape::metrics {
namespace {

// One hex corner: kappa(T)/3 = |T| |cof T| / (3 det T).
void add_corner(ElementQuality& q, double& sum_mu, const Eigen::Matrix3d& T) {
  const Eigen::Matrix3d C = cofactor(T);
  const double det = T.col(0).dot(C.col(0));
  const double lengths = T.col(0).norm() * T.col(1).norm() * T.col(2).norm();
  q.scaled_jacobian = std::min(q.scaled_jacobian, lengths > 0 ? std::clamp(det / lengths, -1.0, 1.0) : 0.0);
  if (!(det > 0.0)) {
    q.tangled = true;
    return;
  }
  const double c = std::sqrt(T.squaredNorm() * C.squaredNorm()) / (3.0 * det);
  q.worst_condition = std::max(q.worst_condition, c);
  sum_mu += c * c;
}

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

ElementQuality hex_quality(const Eigen::Matrix<double, 3, 8>& x) {
  ElementQuality q;
  q.scaled_jacobian = 1.0;
  double sum_mu = 0.0;
  for (int k = 0; k < 8; ++k) {
    const int* nb = mesh::kHexCornerNeighbors[k];
    Eigen::Matrix3d T;
    for (int j = 0; j < 3; ++j) T.col(j) = x.col(nb[j]) - x.col(k);
    add_corner(q, sum_mu, T);
  }
  finish(q, sum_mu, 8);
  return q;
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
  std::vector<ElementQuality> q(mesh.cells.size());
  const int m = mesh.num_cells();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < m; ++c) {
    if constexpr (K == 8) q[c] = hex_quality(mesh::cell_points(mesh, c));
    else q[c] = quad_quality(mesh::cell_points(mesh, c));
  }
  return q;
}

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

}  // namespace hexshape::metrics

namespace hexshape::metrics {

CellStats hex_stats_soa(const double* x) { return cell_stats(corner_terms(hex_corner_matrices(x))); }

}  // namespace hexshape::metrics
