// newton-colour: nonlinear block Gauss-Seidel on F, one free node at a time, with a 3x3 Newton
// step per node. Each free node minimizes the part of F that depends on it (the corners of its
// cells that move with it) with the others held, so every accepted move lowers F.
//
// The free nodes are coloured so that no two nodes of one colour share an active cell (greedy,
// in node order: 8 colours on a structured hex grid); the nodes of one colour are independent,
// so they move in parallel (OpenMP over each colour, no atomics) and the result does not depend
// on the number of threads.
//
// The node's step: delta = -H^-1 g with g, H the gradient and Hessian of its local sum. For hexes
// under the condition metric with the worst-corner measure (the fast preset's problem) they are
// in closed form (node_newton.hpp); otherwise (quads, other metrics, the RMS measure, target matrices) they are
// central and forward differences of NodeNeighbourhood::local_value. An H that is not positive definite is
// replaced by the one with its eigenvalues' magnitudes (floored at a small fraction of the
// largest). The step is capped at `max_step` shortest edges around the node and halved until it
// is untangled and satisfies the Armijo test on the exact local sum; if none does, the node
// stays. No tangled state is ever accepted: a node's move changes only its own cells.
//
// One sweep over all colours is one iteration; F is evaluated (and the mesh's quality recorded)
// after each sweep. Converged when a sweep lowers F by less than `tolerance` relative, or moves
// no node.
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/node_colouring.hpp"
#include "optimizers/node_neighbourhood.hpp"
#include "optimizers/node_newton.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Free node -> (active cell, corner), CSR.
struct Incidence {
  std::vector<int> offsets;
  std::vector<int> cell;
  std::vector<std::uint8_t> corner;
};

Incidence incidence_of(const Problem& problem, const NodeNeighbourhood& view) {
  const mesh::FreeNodes& free = problem.free_nodes();
  Incidence inc;
  inc.offsets.assign(free.size() + 1, 0);
  for (int c : problem.active_cells())
    for (int v : view.cell_nodes(c))
      if (free.index[v] >= 0) ++inc.offsets[free.index[v] + 1];
  for (int i = 0; i < free.size(); ++i) inc.offsets[i + 1] += inc.offsets[i];
  inc.cell.resize(inc.offsets.back());
  inc.corner.resize(inc.offsets.back());
  std::vector<int> fill(inc.offsets.begin(), inc.offsets.end() - 1);
  for (int c : problem.active_cells()) {
    const auto nodes = view.cell_nodes(c);
    for (int k = 0; k < static_cast<int>(nodes.size()); ++k)
      if (const int i = free.index[nodes[k]]; i >= 0) {
        inc.cell[fill[i]] = c;
        inc.corner[fill[i]] = static_cast<std::uint8_t>(k);
        ++fill[i];
      }
  }
  return inc;
}

// Greedy colouring (node_colouring.hpp) of the free nodes over the active cells, in node order.
std::vector<std::vector<int>> colour_classes(const Problem& problem, const NodeNeighbourhood& view, const Incidence& inc) {
  const mesh::FreeNodes& free = problem.free_nodes();
  return greedy_colour_classes(free.size(), [&](int i, auto&& f) {
    for (int a = inc.offsets[i]; a < inc.offsets[i + 1]; ++a)
      for (int v : view.cell_nodes(inc.cell[a]))
        if (const int j = free.index[v]; j >= 0) f(j);
  });
}

// The Newton direction -H^-1 g, with H made positive definite when it is not.
Eigen::Vector3d newton_direction(const Eigen::Matrix3d& H, const Eigen::Vector3d& g) {
  Eigen::LLT<Eigen::Matrix3d> llt(H);
  if (llt.info() == Eigen::Success) return -llt.solve(g);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(H);
  Eigen::Vector3d lambda = eig.eigenvalues().cwiseAbs();
  const double floor = std::max(1e-8 * lambda.maxCoeff(), 1e-300);
  lambda = lambda.cwiseMax(floor);
  const Eigen::Matrix3d& V = eig.eigenvectors();
  return -(V * (V.transpose() * g).cwiseQuotient(lambda));
}

class NewtonColour final : public Optimizer {
 public:
  std::string name() const override { return "newton-colour"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    settings_ = NewtonColourSettings::parse(options.settings);
    IterationMonitor monitor(problem, options, name());
    const int nf = problem.num_free_nodes();
    double f = problem.value(x.data());
    if (auto end = monitor.start(x.data(), f, nullptr)) return *end;

    const NodeNeighbourhood& view = problem.neighbourhood();
    const Incidence inc = incidence_of(problem, view);
    const std::vector<std::vector<int>> classes = colour_classes(problem, view, inc);
    closed_form_ = problem.corners_per_cell() == 8 && problem.metric().name() == "condition" &&
                   problem.options().measure == ElementMeasure::kWorstCorner &&
                   problem.options().target_matrix == metrics::TargetKind::kIdeal;
    model_ = {problem.floor(), metrics::Power{}};  // the paper's F: no power
    int max_valence = 0;
    for (int i = 0; i < nf; ++i) max_valence = std::max(max_valence, inc.offsets[i + 1] - inc.offsets[i]);
    const int threads = problem.options().threads > 0 ? problem.options().threads : omp_get_max_threads();
    scratch_.assign(threads, std::vector<Eigen::Matrix<double, 3, 8>>(max_valence));

    long steps = 0, stays = 0;
    auto counts = [&] {
      return "; " + std::to_string(classes.size()) + " colours, " + std::to_string(steps) + " node steps, " +
             std::to_string(stays) + " kept in place";
    };
    for (int sweep = 1;; ++sweep) {
      long moved = 0, kept = 0;
      for (const auto& nodes : classes) {
        const int n = static_cast<int>(nodes.size());
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) reduction(+ : moved, kept) if (n >= 2048)
        for (int t = 0; t < n; ++t) {
          const int i = nodes[t];
          bool any = false;
          for (int s = 0; s < settings_.newton_steps; ++s) {
            if (!step(problem, view, inc, i, x.data())) break;
            any = true;
          }
          (any ? moved : kept) += 1;
        }
        if (auto stop = monitor.check_limits()) {
          f = problem.value(x.data());
          return monitor.finish(*stop, IterationMonitor::describe(*stop) + counts(), x.data(), f);
        }
      }
      steps += moved;
      stays += kept;
      const double previous = f;
      f = problem.value(x.data());
      if (auto stop = monitor.record(sweep, x.data(), f, nullptr))
        return monitor.finish(*stop, IterationMonitor::describe(*stop) + counts(), x.data(), f);
      if (moved == 0 || previous - f <= settings_.tolerance * (std::abs(f) + 1e-300))
        return monitor.finish(Status::kConverged,
                              "converged: a sweep lowered F by less than " + std::to_string(settings_.tolerance) +
                                  " relative" + counts(),
                              x.data(), f);
    }
  }

 private:
  // One Newton step of free node i; false when the node stays (no descent step found).
  bool step(const Problem& problem, const NodeNeighbourhood& view, const Incidence& inc, int i, double* x) const {
    const int begin = inc.offsets[i], count = inc.offsets[i + 1] - begin;
    double* xi = x + 3 * i;
    const Eigen::Vector3d x0(xi[0], xi[1], xi[2]);
    double shortest = kInf;
    const Eigen::Vector3d p0 = view.position(problem.free_nodes().nodes[i], x);
    for (int v : view.edge_neighbors(i)) shortest = std::min(shortest, (view.position(v, x) - p0).norm());
    if (!(shortest > 0.0 && shortest < kInf)) return false;

    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    double f0;
    std::vector<Eigen::Matrix<double, 3, 8>>& X = scratch_[omp_get_thread_num()];
    if (closed_form_) {
      for (int a = 0; a < count; ++a) {
        const auto nodes = view.cell_nodes(inc.cell[begin + a]);
        for (int k = 0; k < 8; ++k) X[a].col(k) = view.position(nodes[k], x);
      }
      f0 = closed_form_sum(inc, begin, count, X, &g, &H);
    } else {
      f0 = differences(view, i, x, 1e-4 * shortest, g, H);
    }
    if (!(f0 < kInf) || !(g.squaredNorm() > 0.0)) return false;

    Eigen::Vector3d d = newton_direction(H, g);
    const double length = d.norm();
    if (!(length > 0.0) || !std::isfinite(length)) return false;
    const double cap = settings_.max_step * shortest;
    if (length > cap) d *= cap / length;
    const double slope = g.dot(d);
    if (!(slope < 0.0)) return false;
    double t = 1.0;
    for (int trial = 0; trial < settings_.max_backtracks; ++trial, t *= 0.5) {
      for (int e = 0; e < 3; ++e) xi[e] = x0[e] + t * d[e];
      double ft;
      if (closed_form_) {
        const Eigen::Vector3d p = view.position(problem.free_nodes().nodes[i], x);
        for (int a = 0; a < count; ++a) X[a].col(inc.corner[begin + a]) = p;
        ft = closed_form_sum(inc, begin, count, X, nullptr, nullptr);
      } else {
        ft = view.local_value(i, x);
      }
      if (ft <= f0 + settings_.armijo * t * slope) return true;  // false for +infinity (tangled)
    }
    for (int e = 0; e < 3; ++e) xi[e] = x0[e];
    return false;
  }

  // The local sum over the corners that move with the node (each cell's node is X[a].col(corner)).
  double closed_form_sum(const Incidence& inc, int begin, int count, const std::vector<Eigen::Matrix<double, 3, 8>>& X,
                         Eigen::Vector3d* g, Eigen::Matrix3d* H) const {
    double sum = 0.0;
    for (int a = 0; a < count; ++a) {
      const AffectedCorners& ac = kAffected[inc.corner[begin + a]];
      for (int c = 0; c < 4; ++c) {
        const double term = corner_term(model_, X[a], ac.corner[c], ac.edge[c], g, H);
        if (!(term < kInf)) return kInf;
        sum += term;
      }
    }
    return sum;
  }

  // Local sum at x, its gradient (central differences) and Hessian (second differences) in
  // node i's variables, step h. +infinity when a shifted point is tangled.
  static double differences(const NodeNeighbourhood& view, int i, double* x, double h, Eigen::Vector3d& g,
                            Eigen::Matrix3d& H) {
    double* xi = x + 3 * i;
    const double f0 = view.local_value(i, x);
    auto at = [&](int a, double ha, int b, double hb) {
      xi[a] += ha;
      if (b >= 0) xi[b] += hb;
      const double v = view.local_value(i, x);
      xi[a] -= ha;
      if (b >= 0) xi[b] -= hb;
      return v;
    };
    double plus[3], minus[3];
    for (int a = 0; a < 3; ++a) {
      plus[a] = at(a, h, -1, 0);
      minus[a] = at(a, -h, -1, 0);
      if (!(plus[a] < kInf && minus[a] < kInf)) return kInf;
      g[a] = (plus[a] - minus[a]) / (2 * h);
      H(a, a) = (plus[a] - 2 * f0 + minus[a]) / (h * h);
    }
    for (int a = 0; a < 3; ++a)
      for (int b = a + 1; b < 3; ++b) {
        const double both = at(a, h, b, h);
        if (!(both < kInf)) return kInf;
        H(a, b) = H(b, a) = (both - plus[a] - plus[b] + f0) / (h * h);
      }
    return f0;
  }

  static inline const AffectedCorners kAffected[8] = {affected_corners(0), affected_corners(1), affected_corners(2),
                                                      affected_corners(3), affected_corners(4), affected_corners(5),
                                                      affected_corners(6), affected_corners(7)};
  NewtonColourSettings settings_;
  bool closed_form_ = false;
  NodeModel model_;
  mutable std::vector<std::vector<Eigen::Matrix<double, 3, 8>>> scratch_;  // per thread: the cells around a node
};

}  // namespace

std::unique_ptr<Optimizer> make_newton_colour(const std::string&) { return std::make_unique<NewtonColour>(); }

}  // namespace hexshape::optimizers
