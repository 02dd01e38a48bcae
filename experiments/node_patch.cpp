#include "experiments/node_patch.hpp"

#include "mesh/element_geometry.hpp"
#include "metrics/element_objective.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hexshape::experiments {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double min_corner_determinant(const NodePatch& patch, const Eigen::Matrix3Xd& p) {
  double m = kInf;
  for (const auto& h : patch.hexes) {
    Eigen::Matrix<double, 3, 8> x;
    for (int k = 0; k < 8; ++k) x.col(k) = p.col(h[k]);
    for (double d : mesh::hex_corner_determinants(x)) m = std::min(m, d);
  }
  for (const auto& q : patch.quads)
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d e1 = p.col(q[mesh::kQuadCornerNeighbors[k][0]]) - p.col(q[k]);
      const Eigen::Vector3d e2 = p.col(q[mesh::kQuadCornerNeighbors[k][1]]) - p.col(q[k]);
      m = std::min(m, e1.x() * e2.y() - e1.y() * e2.x());
    }
  return m;
}

// Jacobi sweeps of x_v <- mean of its edge neighbours over the free nodes.
void laplacian_free_nodes(const NodePatch& patch, Eigen::Matrix3Xd& p, int sweeps) {
  std::vector<std::vector<int>> neighbours(patch.points.cols());
  auto add_edge = [&](int a, int b) {
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  };
  for (const auto& q : patch.quads)
    for (const auto& e : mesh::kQuadEdges) add_edge(q[e[0]], q[e[1]]);
  for (const auto& h : patch.hexes)
    for (const auto& e : mesh::kHexEdges) add_edge(h[e[0]], h[e[1]]);
  for (int s = 0; s < sweeps; ++s) {
    const Eigen::Matrix3Xd old = p;
    for (int v : patch.free_nodes) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int w : neighbours[v]) sum += old.col(w);
      // Each edge appears once per cell that holds it; the mean is unaffected by the repeats.
      p.col(v) = sum / static_cast<double>(neighbours[v].size());
    }
  }
}

}  // namespace

std::string_view patch_kind_name(PatchKind kind) {
  switch (kind) {
    case PatchKind::Quad1: return "quad-1";
    case PatchKind::Hex1: return "hex-1";
    case PatchKind::Quad2: return "quad-2";
    case PatchKind::Hex2: return "hex-2";
  }
  return "?";
}

std::optional<PatchKind> parse_patch_kind(std::string_view name) {
  for (PatchKind k : kAllPatchKinds)
    if (patch_kind_name(k) == name) return k;
  return std::nullopt;
}

std::vector<int> NodePatch::fixed_nodes() const {
  std::vector<bool> is_free(points.cols(), false);
  for (int v : free_nodes) is_free[v] = true;
  std::vector<int> fixed;
  for (int v = 0; v < points.cols(); ++v)
    if (!is_free[v]) fixed.push_back(v);
  return fixed;
}

NodePatch regular_patch(PatchKind kind) {
  NodePatch patch;
  patch.kind = kind;
  const bool two = kind == PatchKind::Quad2 || kind == PatchKind::Hex2;
  const double half_x = two ? 1.5 : 1.0;
  if (kind == PatchKind::Quad1 || kind == PatchKind::Quad2) {
    const mesh::QuadMesh m = mesh::structured_rectangle(two ? 3 : 2, 2, {-half_x, -1.0}, {half_x, 1.0});
    patch.dim = 2;
    patch.points = m.points;
    patch.quads = m.cells;
  } else {
    const mesh::HexMesh m = mesh::structured_box(two ? 3 : 2, 2, 2, {-half_x, -1.0, -1.0}, {half_x, 1.0, 1.0});
    patch.dim = 3;
    patch.points = m.points;
    patch.hexes = m.cells;
  }
  const double eps = 1e-12;
  for (int v = 0; v < patch.points.cols(); ++v) {
    const Eigen::Vector3d p = patch.points.col(v);
    bool interior = std::abs(p.x()) < half_x - eps && std::abs(p.y()) < 1.0 - eps;
    if (patch.dim == 3) interior = interior && std::abs(p.z()) < 1.0 - eps;
    if (interior) patch.free_nodes.push_back(v);
  }
  return patch;
}

NodePatch random_patch(PatchKind kind, double amplitude, mesh::SplitMix64& rng, int max_draws, int* draws) {
  const NodePatch regular = regular_patch(kind);
  const std::vector<int> fixed = regular.fixed_nodes();
  for (int draw = 1; draw <= max_draws; ++draw) {
    NodePatch patch = regular;
    for (int v : fixed)
      for (int d = 0; d < patch.dim; ++d) patch.points(d, v) += rng.uniform(-amplitude, amplitude);
    bool ok = min_corner_determinant(patch, patch.points) > 0.0;
    if (!ok) {
      laplacian_free_nodes(patch, patch.points, 20);
      ok = min_corner_determinant(patch, patch.points) > 0.0;
    }
    if (ok) {
      if (draws) *draws = draw;
      return patch;
    }
  }
  throw std::runtime_error("random_patch: no untangled configuration in " + std::to_string(max_draws) +
                           " draws (amplitude too large?)");
}

PatchObjective::PatchObjective(NodePatch patch, const metrics::ShapeMetric& metric)
    : patch_(std::move(patch)), metric_(metric) {}

Eigen::VectorXd PatchObjective::reference() const {
  Eigen::VectorXd x(dimension());
  for (std::size_t i = 0; i < patch_.free_nodes.size(); ++i)
    for (int d = 0; d < patch_.dim; ++d) x[patch_.dim * i + d] = patch_.points(d, patch_.free_nodes[i]);
  return x;
}

Eigen::Matrix3Xd PatchObjective::points_at(const Eigen::VectorXd& x) const {
  Eigen::Matrix3Xd p = patch_.points;
  for (std::size_t i = 0; i < patch_.free_nodes.size(); ++i)
    for (int d = 0; d < patch_.dim; ++d) p(d, patch_.free_nodes[i]) = x[patch_.dim * i + d];
  return p;
}

double PatchObjective::value(const Eigen::VectorXd& x) const { return evaluate(x, nullptr); }

double PatchObjective::value_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const {
  return evaluate(x, &gradient);
}

double PatchObjective::min_determinant(const Eigen::VectorXd& x) const {
  return min_corner_determinant(patch_, points_at(x));
}

double PatchObjective::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  const Eigen::Matrix3Xd p = points_at(x);
  // Node -> free index (or -1), for scattering node gradients into dF/dx.
  auto free_index = [&](int v) {
    for (std::size_t i = 0; i < patch_.free_nodes.size(); ++i)
      if (patch_.free_nodes[i] == v) return static_cast<int>(i);
    return -1;
  };
  if (gradient) gradient->setZero(dimension());
  auto scatter = [&](int node, double gx, double gy, double gz) {
    const int i = free_index(node);
    if (i < 0) return;
    const int base = patch_.dim * i;
    (*gradient)[base] += gx;
    (*gradient)[base + 1] += gy;
    if (patch_.dim == 3) (*gradient)[base + 2] += gz;
  };
  double sum = 0.0;
  for (const auto& h : patch_.hexes) {
    double xs[24], gs[24];
    for (int k = 0; k < 8; ++k)
      for (int d = 0; d < 3; ++d) xs[3 * k + d] = p(d, h[k]);
    const double s = metrics::ElementObjective(metric_, 0.0).hex(xs, gradient ? gs : nullptr);
    if (!(s < kInf)) return kInf;
    sum += s;
    if (gradient)
      for (int k = 0; k < 8; ++k) scatter(h[k], gs[3 * k], gs[3 * k + 1], gs[3 * k + 2]);
  }
  for (const auto& q : patch_.quads) {
    for (int k = 0; k < 4; ++k) {
      const int a = q[mesh::kQuadCornerNeighbors[k][0]], b = q[mesh::kQuadCornerNeighbors[k][1]];
      const Eigen::Vector2d e1 = (p.col(a) - p.col(q[k])).head<2>();
      const Eigen::Vector2d e2 = (p.col(b) - p.col(q[k])).head<2>();
      Eigen::Matrix2d T;
      T.col(0) = e1;
      T.col(1) = e2;
      Eigen::Matrix2d g;
      const double mu = metric_.corner(T, gradient ? &g : nullptr);
      if (!(mu < kInf)) return kInf;
      sum += mu;
      if (gradient) {
        scatter(a, g(0, 0), g(1, 0), 0.0);
        scatter(b, g(0, 1), g(1, 1), 0.0);
        scatter(q[k], -g(0, 0) - g(0, 1), -g(1, 0) - g(1, 1), 0.0);
      }
    }
  }
  const double scale = 1.0 / ((patch_.is_hex() ? 8.0 : 4.0) * patch_.cells());
  if (gradient) *gradient *= scale;
  return sum * scale - 1.0;
}

// Small dense vector algebra in plain loops: the dimensions here are 2..6, and GCC 12 warns
// spuriously about Eigen's AVX-512 reductions on dynamic vectors.
namespace {

double dot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}
double norm(const Eigen::VectorXd& a) { return std::sqrt(dot(a, a)); }
double max_abs(const Eigen::VectorXd& a) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i]));
  return m;
}
// y = -H g
Eigen::VectorXd minus_product(const Eigen::MatrixXd& H, const Eigen::VectorXd& g) {
  Eigen::VectorXd y(g.size());
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < g.size(); ++j) s += H(i, j) * g[j];
    y[i] = -s;
  }
  return y;
}

}  // namespace

Minimum minimize(const SmoothFunction& f, Eigen::VectorXd start, const MinimizeOptions& options) {
  const Eigen::Index n = start.size();
  Minimum m;
  m.x = std::move(start);
  Eigen::VectorXd g(n), g_new(n);
  m.value = f(m.x, &g);
  if (!(m.value < kInf)) throw std::invalid_argument("minimize: the start point is outside the domain");
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n);
  bool fresh = true;  // H is the identity: scale the first step by the step cap
  for (m.iterations = 0; m.iterations < options.max_iterations; ++m.iterations) {
    if (max_abs(g) < options.gradient_tolerance) break;
    Eigen::VectorXd p = minus_product(H, g);
    if (!(dot(g, p) < 0.0)) {
      H.setIdentity();
      fresh = true;
      p = -g;
    }
    const double length = norm(p);
    if (fresh || length > options.max_step) p *= std::min(1.0, options.max_step / length);
    const double slope = dot(g, p);
    double alpha = 1.0, f_new = kInf;
    Eigen::VectorXd x_new;
    for (int tries = 0; tries < 60; ++tries, alpha *= 0.5) {
      x_new = m.x + alpha * p;
      f_new = f(x_new, &g_new);
      if (f_new < kInf && f_new <= m.value + 1e-4 * alpha * slope) break;
      f_new = kInf;
    }
    if (!(f_new < kInf)) {
      if (fresh) break;  // no descent even along -g: a (numerical) minimum
      H.setIdentity();
      fresh = true;
      continue;
    }
    const Eigen::VectorXd s = x_new - m.x, y = g_new - g;
    const double sy = dot(s, y);
    if (sy > 1e-300) {
      // BFGS update of the inverse Hessian: H <- (I - rho s y^t) H (I - rho y s^t) + rho s s^t.
      if (fresh) H *= sy / dot(y, y);
      const Eigen::VectorXd Hy = -minus_product(H, y);
      const double rho = 1.0 / sy, c = rho * rho * dot(y, Hy) + rho;
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j) H(i, j) += c * s[i] * s[j] - rho * (Hy[i] * s[j] + s[i] * Hy[j]);
      fresh = false;
    }
    const double decrease = m.value - f_new;
    m.x = x_new;
    m.value = f_new;
    g = g_new;
    if (decrease <= 1e-16 * (1.0 + std::abs(m.value)) && norm(s) < 1e-14) break;
  }
  m.gradient_norm = max_abs(g);
  return m;
}

Minimum minimize(const PatchObjective& objective, Eigen::VectorXd start, const MinimizeOptions& options) {
  return minimize([&](const Eigen::VectorXd& x, Eigen::VectorXd* g) { return g ? objective.value_and_gradient(x, *g) : objective.value(x); },
                  std::move(start), options);
}

}  // namespace hexshape::experiments
