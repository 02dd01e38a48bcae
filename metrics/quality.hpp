#pragma once
// Element quality measures for reports, all from the corner matrices A_k of the paper's Table I.
// Quads follow Verdict's convention in 3D: edge lengths as they are and the corner area
// (e1 x e2) . n signed along the quad normal n (mesh::quad_normal), so a quad corner has
// kappa/2 = (|e1|^2 + |e2|^2) / (2 area); for planar quads this is exactly the 2x2 corner matrix.
//   worst_condition = max_k kappa(A_k) / n          (n = 3 hex, 2 quad; Verdict's hex condition)
//   rms_condition   = sqrt(mean_k (kappa(A_k)/n)^2) (= sqrt(1 / shape))
//   shape           = K / sum_k (kappa(A_k)/n)^2    (the paper's f_n; 0 when tangled)
//   scaled_jacobian = min_k det(A_k) / (|e1| |e2| |e3|)  (quads: det / (|e1| |e2|)), in [-1, 1]
//   tangled         = some det(A_k) <= 0
// kappa is the Frobenius condition number |A| |A^-1|. Tangled elements have infinite condition.
#include "mesh/cell_mesh.hpp"
#include "mesh/mesh_file.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <span>
#include <vector>

namespace hexshape::metrics {

struct ElementQuality {
  double worst_condition = 0;
  double rms_condition = 0;
  double shape = 0;
  double scaled_jacobian = 0;
  bool tangled = false;
};

ElementQuality hex_quality(const Eigen::Matrix<double, 3, 8>& x);
// The same from coordinates in structure-of-arrays order (x[8 d + k] is coordinate d of node k).
ElementQuality hex_quality_soa(const double* x);
ElementQuality quad_quality(const Eigen::Matrix<double, 3, 4>& x);

// Every cell's quality (one assessment pass over the mesh).
template <int K>
std::vector<ElementQuality> cell_qualities(const mesh::CellMesh<K>& mesh);
// Recomputes qualities[c] for the cells c in `which` from `points` (one assessment pass over
// those cells; the others keep theirs). threads 0: OpenMP's default.
template <int K>
void update_cell_qualities(const Eigen::Matrix3Xd& points, const std::vector<std::array<int, K>>& cells,
                           std::span<const int> which, std::vector<ElementQuality>& qualities, int threads = 0);
// Assessment passes made in this process (cell_qualities and update_cell_qualities calls), so a
// test can check that each mesh state is assessed once.
long assessment_passes();

struct Stats {
  double min = 0, mean = 0, max = 0;
  int count = 0;  // elements the statistic is over
};

struct HistogramBin {
  double lo, hi;  // [lo, hi); hi = +infinity for the last bin
  int count;
};

// The figures `hexshape quality` prints. condition and shape are over untangled elements,
// scaled_jacobian over all of them. objective is the paper's F = (1/N) sum_n 1/f_n - 1 over all
// elements (+infinity when one is tangled).
struct QualitySummary {
  int cells = 0;
  int nodes = 0;  // nodes used by some cell
  int tangled = 0;
  Stats condition, rms_condition, shape, scaled_jacobian;
  double objective = 0;
  std::vector<HistogramBin> condition_histogram;
};

QualitySummary summarize(const std::vector<ElementQuality>& qualities, int nodes);
template <int K>
QualitySummary summarize(const mesh::CellMesh<K>& mesh);

// The quality of one mesh state, computed once and read by everything that reports it: the
// optimizers' before/after summary, do-no-harm, and the per-cell output arrays.
struct QualityAssessment {
  std::vector<ElementQuality> cells;
  QualitySummary summary;
};
template <int K>
QualityAssessment assess(const mesh::CellMesh<K>& mesh);

// Keys: cells, nodes, tangled, condition {min, mean, max}, rms_condition, shape,
// scaled_jacobian, objective (null when infinite), histogram [{lo, hi, count}].
nlohmann::json to_json(const QualitySummary& summary);

// Per-cell arrays for the VTU/VTK writers: shape, condition (worst corner kappa/n; -1 when
// tangled), scaled_jacobian, tangled (0/1).
std::vector<mesh::Field> quality_fields(const std::vector<ElementQuality>& qualities);

}  // namespace hexshape::metrics
