#include "optimizers/untangle_problem.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"
#include "mesh/topology.hpp"
#include "metrics/kernel_metric.hpp"
#include "optimizers/node_gradient.hpp"
#include "optimizers/node_map.hpp"

#include <Eigen/Geometry>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sums over fixed blocks of cells keep the result independent of the thread count.
constexpr int kBlock = 256;
// Below this many blocks a loop runs on one thread: on a shared machine each fork/join can wait
// a scheduler time slice, which costs more than a few thousand cells take.
constexpr int kParallelBlocks = 16;

using metrics::cofactor;

// h(alpha) = (alpha + sqrt(alpha^2 + 4 delta^2)) / 2 and r = sqrt(alpha^2 + 4 delta^2), so that
// h'(alpha) = h / r. For alpha < 0 the sum cancels, so h is computed as 2 delta^2 / (r - alpha).
struct Regularized {
  double h, r;
};
inline Regularized regularize(double alpha, double delta) {
  const double r = std::sqrt(alpha * alpha + 4.0 * delta * delta);
  const double h = alpha >= 0.0 ? 0.5 * (alpha + r) : 2.0 * delta * delta / (r - alpha);
  return {h, r};
}

// One corner's term of the objective and its derivative with respect to the corner matrix T
// (n x n). `C` is cof(T), alpha = det T.
template <int n>
double corner_term(const Eigen::Matrix<double, n, n>& T, const Eigen::Matrix<double, n, n>& C, double alpha,
                   bool knupp, double beta, double q, RegularizedMetric metric, double delta,
                   Eigen::Matrix<double, n, n>* d) {
  if (knupp) {
    if (alpha >= beta) {
      if (d) d->setZero();
      return 0.0;
    }
    const double t = 2.0 * (beta - alpha) / beta;
    const double tq1 = q == 1.0 ? 1.0 : std::pow(t, q - 1.0);
    if (d) *d = (-2.0 * q * tq1 / beta) * C;
    return tq1 * t;
  }
  const Regularized reg = regularize(alpha, delta);
  if (!(reg.h > 0.0)) return kInf;
  const double a = T.squaredNorm();
  if (metric == RegularizedMetric::kMeanRatio) {
    const double c = n == 3 ? 1.0 / (3.0 * std::cbrt(reg.h * reg.h)) : 1.0 / (2.0 * reg.h);
    const double mu = a * c;
    if (d) *d = (2.0 * c) * T - (2.0 / n) * (mu / reg.r) * C;
    return mu;
  }
  if constexpr (n == 3) {
    const double b = C.squaredNorm();
    const double inv = 1.0 / (9.0 * reg.h * reg.h);
    const double mu = a * b * inv;
    if (d) *d = (2.0 * b * inv) * T + (2.0 * a * inv) * (a * T - T * (T.transpose() * T)) - (2.0 * mu / reg.r) * C;
    return mu;
  } else {
    const double rho = a / (2.0 * reg.h);
    if (d) *d = (2.0 * rho) * (T / reg.h - (rho / reg.r) * C);
    return rho * rho;
  }
}

// An orthonormal in-plane frame (u, v) of a quad's reference normal, u x v = normal.
struct Frame {
  Eigen::Vector3d u, v, n;
};

template <int K>
class CellUntangleProblem final : public UntangleProblem {
 public:
  CellUntangleProblem(const mesh::CellMesh<K>& mesh, int threads, std::shared_ptr<const boundary::SurfaceModel> surface,
                      std::shared_ptr<const Distribution> distribution)
      : cells_(mesh.cells),
        points_(mesh.points),
        threads_(threads > 0 ? threads : omp_get_max_threads()),
        distribution_(std::move(distribution)) {
    const mesh::Topology<K> topology = mesh::build_topology(mesh);
    mesh::FreeNodes free = movable_nodes(mesh, topology, surface.get());
    const int m = mesh.num_cells();
    // Distributed: `movable` from each node's owner; the variables are the owned movable nodes.
    std::vector<std::uint8_t> movable(mesh.num_points(), 0);
    if (distribution_) {
      movable = movable_anywhere(*distribution_, free.nodes, mesh.num_points());
      mesh::FreeNodes owned;
      owned.index.assign(mesh.num_points(), -1);
      for (int v : free.nodes)
        if (distribution_->owned[v]) {
          owned.index[v] = owned.size();
          owned.nodes.push_back(v);
        }
      free = std::move(owned);
    } else {
      for (int v : free.nodes) movable[v] = 1;
    }
    own_cells_ = distribution_ ? distribution_->own_cells : m;
    free_nodes_ = free.nodes;
    free_index_ = free.index;
    node_map_ = NodeMap(std::move(surface), free);
    free_ = free;
    if constexpr (K == 4) frames_ = reference_frames(mesh, topology);

    // Cells that can move, their scale, and the corners nothing can fix (the own cells of a
    // piece; its ghost cells around a node it owns are in E too, for that node's gradient).
    double sums[5] = {0.0};  // sum |det| (exact: below), corners, stuck corners, stuck cells, cells that move
    ExactSum absolute_determinants;
    std::vector<int> slot_of(m, -1);
    for (int c = 0; c < m; ++c) {
      const bool own = c < own_cells_;
      bool moves = false, moves_here = false;
      for (int v : cells_[c]) {
        moves |= movable[v] != 0;
        moves_here |= free_index_[v] >= 0;
      }
      if (!(own ? moves : moves_here)) {
        if (own) count_stuck(c, movable, sums);
        continue;
      }
      slot_of[c] = static_cast<int>(active_.size());
      active_.push_back(c);
      if (!own) continue;
      count_stuck(c, movable, sums);
      double det[K];
      determinants(c, det);
      for (double d : det) absolute_determinants.add(std::abs(d));
      sums[1] += K;
      sums[4] += 1;
    }
    own_active_ = static_cast<int>(std::lower_bound(active_.begin(), active_.end(), own_cells_) - active_.begin());
    {
      ExactSum exact[5];
      exact[0] = absolute_determinants;
      for (int k = 1; k < 5; ++k) exact[k].add(sums[k]);
      reduction().sum_exact(exact, 5, sums);
    }
    scale_ = sums[1] > 0 && sums[0] > 0.0 ? sums[0] / sums[1] : 1.0;
    stuck_corners_ = static_cast<int>(sums[2]);
    stuck_cells_ = static_cast<int>(sums[3]);
    total_active_ = static_cast<long>(sums[4]);

    x0_.resize(3 * free_nodes_.size());
    for (std::size_t i = 0; i < free_nodes_.size(); ++i) x0_.segment<3>(3 * i) = points_.col(free_nodes_[i]);

    // A node's terms are added in the whole mesh's cell order (a piece lists its own cells first,
    // then its ghosts), so that a piece's gradient has one process's bits.
    gather_offsets_.assign(free_nodes_.size() + 1, 0);
    std::vector<std::pair<int, int>> around;
    for (std::size_t i = 0; i < free_nodes_.size(); ++i) {
      const int v = free_nodes_[i];
      around.clear();
      for (int e = topology.node_offsets[v]; e < topology.node_offsets[v + 1]; ++e)
        if (const int c = topology.node_cells[e]; slot_of[c] >= 0)
          around.emplace_back(distribution_ ? distribution_->global_cell[c] : c, slot_of[c] * K + topology.node_corners[e]);
      std::sort(around.begin(), around.end());
      for (const auto& a : around) gather_.push_back(a.second);
      gather_offsets_[i + 1] = static_cast<int>(gather_.size());
    }

    double edges[2];
    ExactSum exact_edges[2];
    exact_edges[1].add(static_cast<double>(free_nodes_.size()));
    for (int v : free_nodes_) {
      double shortest = kInf;
      for (int e = topology.edge_offsets[v]; e < topology.edge_offsets[v + 1]; ++e)
        shortest = std::min(shortest, (points_.col(topology.edge_neighbors[e]) - points_.col(v)).norm());
      exact_edges[0].add(std::isfinite(shortest) ? shortest : 0.0);
    }
    reduction().sum_exact(exact_edges, 2, edges);
    total_free_nodes_ = static_cast<long>(edges[1]);
    if (edges[1] > 0 && edges[0] > 0.0) typical_edge_ = edges[0] / edges[1];

    cell_grad_.resize(active_.size() * 3 * K);
    block_sums_.resize((active_.size() + kBlock - 1) / kBlock);
    check_blocks_.resize((own_cells_ + kBlock - 1) / kBlock);
  }

  int num_cells() const override { return static_cast<int>(cells_.size()); }
  const Reduction& reduction() const override {
    return distribution_ ? static_cast<const Reduction&>(*distribution_->group) : Reduction::local();
  }

  // The own cells' corners (a piece's ghost cells are their owners'), over all processes.
  CornerCheck check(const double* x) override {
    sync(x);
    const int m = own_cells_;
    const int blocks = static_cast<int>(check_blocks_.size());
#pragma omp parallel for schedule(static) num_threads(threads_) if (blocks >= kParallelBlocks)
    for (int b = 0; b < blocks; ++b) {
      CornerCheck acc;
      acc.min_determinant = kInf;
      const int end = std::min(m, (b + 1) * kBlock);
      for (int c = b * kBlock; c < end; ++c) {
        double det[K];
        determinants(c, det);
        bool tangled = false;
        for (double d : det) {
          acc.min_determinant = std::min(acc.min_determinant, d);
          if (!(d > 0.0)) {
            ++acc.negative_corners;
            tangled = true;
          }
        }
        acc.tangled_cells += tangled;
      }
      check_blocks_[b] = acc;
    }
    CornerCheck all;
    all.min_determinant = kInf;
    for (const auto& b : check_blocks_) {
      all.tangled_cells += b.tangled_cells;
      all.negative_corners += b.negative_corners;
      all.min_determinant = std::min(all.min_determinant, b.min_determinant);
    }
    if (distribution_) {
      double counts[2] = {static_cast<double>(all.tangled_cells), static_cast<double>(all.negative_corners)};
      reduction().sum(counts, 2);
      all.tangled_cells = static_cast<int>(counts[0]);
      all.negative_corners = static_cast<int>(counts[1]);
      all.min_determinant = -reduction().max_of(-all.min_determinant);
    }
    all.min_determinant /= scale_;
    return all;
  }

  Eigen::Matrix3Xd points_at(const double* x) const override {
    Eigen::Matrix3Xd p = points_;
    for (std::size_t i = 0; i < free_nodes_.size(); ++i) p.col(free_nodes_[i]) = node_map_.position(static_cast<int>(i), x);
    if (distribution_) distribution_->group->exchange(p);
    return p;
  }

 protected:
  double evaluate(const double* x, double* g) override {
    sync(x);
    const int n = static_cast<int>(active_.size());
    if (total_active_ == 0) return 0.0;
    const int blocks = static_cast<int>(block_sums_.size());
    const int own = own_active_;
#pragma omp parallel for schedule(static) num_threads(threads_) if (blocks >= kParallelBlocks)
    for (int b = 0; b < blocks; ++b) {
      ExactSum& sum = block_sums_[b];
      sum = ExactSum();
      const int end = std::min(n, (b + 1) * kBlock);
      for (int s = b * kBlock; s < end; ++s) {
        const double t = cell_term(active_[s], g ? cell_grad_.data() + 3 * K * s : nullptr);
        if (s < own) sum.add(t);  // a ghost cell's term is its owner's
      }
      sum.normalize();
    }
    ExactSum exact;
    for (const ExactSum& s : block_sums_) exact.add_normalized(s);
    double total;
    reduction().sum_exact(&exact, 1, &total);
    const double inv = 1.0 / (static_cast<double>(K) * total_active_);
    if (g && total < kInf) {
      gather_node_gradients(gather_offsets_, gather_, cell_grad_.data(), inv, threads_,
                            static_cast<int>(free_nodes_.size()) >= kParallelBlocks * kBlock, g);
      node_map_.project_gradient(g);
    }
    return total * inv;
  }

 private:
  static constexpr int kNeighbors = K == 8 ? 3 : 2;

  static int neighbor(int k, int j) {
    if constexpr (K == 8) return mesh::kHexCornerNeighbors[k][j];
    else return mesh::kQuadCornerNeighbors[k][j];
  }

  void sync(const double* x) {
    node_map_.place(x, free_, points_, threads_, static_cast<int>(free_nodes_.size()) >= kParallelBlocks * kBlock);
    if (distribution_) distribution_->group->exchange(points_);
  }

  // Corners of cell c with determinant <= 0 none of whose nodes moves: sums[2] and, the cell, sums[3].
  void count_stuck(int c, const std::vector<std::uint8_t>& movable, double* sums) const {
    double det[K];
    determinants(c, det);
    bool stuck = false;
    for (int k = 0; k < K; ++k) {
      bool corner_moves = movable[cells_[c][k]] != 0;
      for (int j = 0; j < kNeighbors; ++j) corner_moves |= movable[cells_[c][neighbor(k, j)]] != 0;
      if (!corner_moves && !(det[k] > 0.0)) {
        sums[2] += 1;
        stuck = true;
      }
    }
    sums[3] += stuck;
  }

  // Corner determinants of cell c at the current points (quads along the reference normal).
  void determinants(int c, double* det) const {
    const auto& cell = cells_[c];
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d p = points_.col(cell[k]);
      const Eigen::Vector3d e1 = points_.col(cell[neighbor(k, 0)]) - p;
      const Eigen::Vector3d e2 = points_.col(cell[neighbor(k, 1)]) - p;
      if constexpr (K == 8) det[k] = e1.dot(e2.cross(points_.col(cell[neighbor(k, 2)]) - p));
      else det[k] = e1.cross(e2).dot(frames_[c].n);
    }
  }

  // sum_k term(A_k) for cell c; with `grad`, its derivative with respect to the cell's nodes.
  double cell_term(int c, double* grad) const {
    const bool knupp = kind_ == Kind::kKnupp;
    const auto& cell = cells_[c];
    Eigen::Matrix<double, 3, K> G;
    if (grad) G.setZero();
    double sum = 0.0;
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d p = points_.col(cell[k]);
      if constexpr (K == 8) {
        Eigen::Matrix3d T;
        for (int j = 0; j < 3; ++j) T.col(j) = points_.col(cell[neighbor(k, j)]) - p;
        const Eigen::Matrix3d C = cofactor(T);
        const double alpha = T.col(0).dot(C.col(0));
        if (knupp && alpha >= beta_) continue;
        Eigen::Matrix3d d;
        const double t = corner_term<3>(T, C, alpha, knupp, beta_, exponent_, metric_, delta_, grad ? &d : nullptr);
        if (!(t < kInf)) return kInf;
        sum += t;
        if (!grad) continue;
        for (int j = 0; j < 3; ++j) G.col(neighbor(k, j)) += d.col(j);
        G.col(k) -= d.rowwise().sum();
      } else {
        const Frame& f = frames_[c];
        const Eigen::Vector3d e1 = points_.col(cell[neighbor(k, 0)]) - p;
        const Eigen::Vector3d e2 = points_.col(cell[neighbor(k, 1)]) - p;
        Eigen::Matrix2d T;
        T << e1.dot(f.u), e2.dot(f.u), e1.dot(f.v), e2.dot(f.v);
        const Eigen::Matrix2d C = cofactor(T);
        const double alpha = T.determinant();
        if (knupp && alpha >= beta_) continue;
        Eigen::Matrix2d d;
        const double t = corner_term<2>(T, C, alpha, knupp, beta_, exponent_, metric_, delta_, grad ? &d : nullptr);
        if (!(t < kInf)) return kInf;
        sum += t;
        if (!grad) continue;
        const Eigen::Vector3d g1 = d(0, 0) * f.u + d(1, 0) * f.v;
        const Eigen::Vector3d g2 = d(0, 1) * f.u + d(1, 1) * f.v;
        G.col(neighbor(k, 0)) += g1;
        G.col(neighbor(k, 1)) += g2;
        G.col(k) -= g1 + g2;
      }
    }
    if (grad) std::copy(G.data(), G.data() + 3 * K, grad);
    return sum;
  }

  // Each quad's reference normal: on a planar mesh the total vector area's direction, otherwise
  // the sum of the vertex areas at its corners (a node's vertex area: the vector areas of the
  // cells around it, in cell order). Distributed, the total and the planarity test's sums are
  // exact over the processes' own cells and nodes, and each vertex area is its owner's (all the
  // cells around an owned node are in the piece) through one exchange, so every piece's normals,
  // its ghost cells' included, are the single process's bits.
  std::vector<Frame> reference_frames(const mesh::CellMesh<K>& mesh, const mesh::Topology<K>& topology) const {
    const int m = mesh.num_cells(), n = mesh.num_points();
    const Distribution* d = distribution_.get();
    std::vector<Eigen::Vector3d> area(m);
    for (int c = 0; c < m; ++c) {
      const auto x = mesh::cell_points(mesh, c);
      area[c] = 0.5 * (x.col(2) - x.col(0)).cross(x.col(3) - x.col(1));
    }
    // The nodes this process counts: the used ones it owns (every node of a piece is used).
    std::vector<int> counted;
    for (int v = 0; v < n; ++v)
      if (topology.node_offsets[v + 1] > topology.node_offsets[v] && (!d || d->owned[v])) counted.push_back(v);
    ExactSum exact[3];
    for (int c = 0; c < own_cells_; ++c)
      for (int k = 0; k < 3; ++k) exact[k].add(area[c](k));
    double sums[4];
    reduction().sum_exact(exact, 3, sums);
    const Eigen::Vector3d total(sums[0], sums[1], sums[2]);
    // Planar when every used node lies within a tiny fraction of the mesh's extent of the plane
    // through their centroid normal to the total vector area.
    bool planar = total.norm() > 0.0;
    if (planar) {
      const Eigen::Vector3d normal = total.normalized();
      double box[6];  // -lo, hi
      std::fill(std::begin(box), std::end(box), -kInf);
      ExactSum centroid[4];
      for (int v : counted)
        for (int k = 0; k < 3; ++k) {
          box[k] = std::max(box[k], -mesh.points(k, v));
          box[3 + k] = std::max(box[3 + k], mesh.points(k, v));
          centroid[k].add(mesh.points(k, v));
        }
      centroid[3].add(static_cast<double>(counted.size()));
      reduction().max(box, 6);
      reduction().sum_exact(centroid, 4, sums);
      const Eigen::Vector3d lo(-box[0], -box[1], -box[2]), hi(box[3], box[4], box[5]);
      const Eigen::Vector3d middle = Eigen::Vector3d(sums[0], sums[1], sums[2]) / std::max(sums[3], 1.0);
      const double tolerance = 1e-9 * (hi - lo).norm();
      double off_plane = 0.0;
      for (int v : counted)
        if (!(std::abs((mesh.points.col(v) - middle).dot(normal)) <= tolerance)) off_plane = 1.0;
      planar = reduction().max_of(off_plane) == 0.0;
    }
    Eigen::Matrix3Xd vertex_area;
    if (!planar) {
      vertex_area = Eigen::Matrix3Xd::Zero(3, n);
      std::vector<std::pair<int, int>> around;  // (cell in the whole mesh's order, cell)
      for (int v : counted) {
        around.clear();
        for (int e = topology.node_offsets[v]; e < topology.node_offsets[v + 1]; ++e) {
          const int c = topology.node_cells[e];
          around.emplace_back(d ? d->global_cell[c] : c, c);
        }
        std::sort(around.begin(), around.end());
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (const auto& a : around) sum += area[a.second];
        vertex_area.col(v) = sum;
      }
      if (d) d->group->exchange(vertex_area);
    }
    std::vector<Frame> frames(m);
    for (int c = 0; c < m; ++c) {
      Eigen::Vector3d normal = total;
      if (!planar) {
        normal.setZero();
        for (int v : mesh.cells[c]) normal += vertex_area.col(v);
        if (normal.norm() == 0.0) normal = area[c];
      }
      if (normal.norm() == 0.0) normal = Eigen::Vector3d::UnitZ();
      frames[c].n = normal.normalized();
      frames[c].u = frames[c].n.unitOrthogonal();
      frames[c].v = frames[c].n.cross(frames[c].u);
    }
    return frames;
  }

  std::vector<std::array<int, K>> cells_;
  Eigen::Matrix3Xd points_;
  int threads_;
  std::vector<int> free_nodes_, free_index_;
  mesh::FreeNodes free_;
  NodeMap node_map_;  // variables -> positions (sliding boundary nodes projected)
  std::vector<Frame> frames_;  // quads only, one per cell
  std::vector<int> active_;
  std::vector<int> gather_offsets_, gather_;
  std::vector<double> cell_grad_;
  std::vector<ExactSum> block_sums_;  // the own cells' terms per block of kBlock slots
  std::vector<CornerCheck> check_blocks_;
  std::shared_ptr<const Distribution> distribution_;
  int own_cells_ = 0, own_active_ = 0;  // one process: every cell
  long total_active_ = 0;               // cells that move, over all processes
};

}  // namespace

std::string to_string(RegularizedMetric m) { return m == RegularizedMetric::kMeanRatio ? "mean-ratio" : "condition"; }

RegularizedMetric parse_regularized_metric(const std::string& text) {
  if (text == "mean-ratio") return RegularizedMetric::kMeanRatio;
  if (text == "condition") return RegularizedMetric::kCondition;
  throw InputError("regularized metric: expected 'mean-ratio' or 'condition', got '" + text + "'");
}

void UntangleProblem::set_knupp(double beta, double exponent) {
  if (!(beta > 0.0)) throw InputError("untangle: beta must be positive");
  if (!(exponent >= 1.0)) throw InputError("untangle: the Knupp exponent must be >= 1");
  kind_ = Kind::kKnupp;
  beta_ = beta * scale_;
  exponent_ = exponent;
}

void UntangleProblem::set_regularized(RegularizedMetric metric, double delta) {
  if (!(delta >= 0.0)) throw InputError("untangle: delta must be >= 0");
  kind_ = Kind::kRegularized;
  metric_ = metric;
  delta_ = delta * scale_;
}

double UntangleProblem::value(const double* x) {
  ++evaluations_;
  return evaluate(x, nullptr);
}

double UntangleProblem::value_and_gradient(const double* x, double* g) {
  ++evaluations_;
  return evaluate(x, g);
}

template <int K>
std::unique_ptr<UntangleProblem> make_untangle_problem(const mesh::CellMesh<K>& mesh, int threads,
                                                       std::shared_ptr<const boundary::SurfaceModel> surface,
                                                       std::shared_ptr<const Distribution> distribution) {
  return std::make_unique<CellUntangleProblem<K>>(mesh, threads, std::move(surface), std::move(distribution));
}

template <int K>
int count_tangled(const mesh::CellMesh<K>& mesh, std::shared_ptr<const Distribution> distribution) {
  if constexpr (K == 8) {
    // A hex's corner determinants need no reference: one pass over the (own) cells, no topology.
    const int m = distribution ? distribution->own_cells : mesh.num_cells();
    int tangled = 0;
#pragma omp parallel for schedule(static) reduction(+ : tangled)
    for (int c = 0; c < m; ++c) tangled += mesh::cell_tangled(mesh::cell_points(mesh, c));
    if (!distribution) return tangled;
    double total = tangled;
    distribution->group->sum(&total, 1);
    return static_cast<int>(total);
  } else {
    CellUntangleProblem<K> problem(mesh, 0, nullptr, std::move(distribution));
    return problem.check(problem.initial_point().data()).tangled_cells;
  }
}

template std::unique_ptr<UntangleProblem> make_untangle_problem(const mesh::CellMesh<8>&, int,
                                                                std::shared_ptr<const boundary::SurfaceModel>,
                                                                std::shared_ptr<const Distribution>);
template std::unique_ptr<UntangleProblem> make_untangle_problem(const mesh::CellMesh<4>&, int,
                                                                std::shared_ptr<const boundary::SurfaceModel>,
                                                                std::shared_ptr<const Distribution>);
template int count_tangled(const mesh::CellMesh<8>&, std::shared_ptr<const Distribution>);
template int count_tangled(const mesh::CellMesh<4>&, std::shared_ptr<const Distribution>);

}  // namespace hexshape::optimizers
