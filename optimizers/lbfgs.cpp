// lbfgs: limited-memory BFGS (Nocedal and Wright, Algorithm 7.4, two-loop recursion) on the
// Problem, with a line search that keeps every iterate untangled. Cheap iterations: the unit
// step is tried first and, when it is accepted (the usual case), the gradient computed with the
// trial is reused, so a typical iteration costs one evaluation with gradient.
//   - Trial points with a tangled element (F = +infinity) are rejected and the step shortened;
//   - Armijo sufficient decrease F(x + a d) <= F(x) + c1 a g.d; backtracking by safeguarded
//     quadratic interpolation;
//   - a curvature pair (s, y) is stored only when s.y > 0, so the inverse Hessian estimate stays
//     positive definite without a Wolfe line search;
//   - no descent step: drop the memory and retry along steepest descent; none there either:
//     stop at a local minimum (as the paper's procedure does).
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

#include <cmath>
#include <deque>
#include <limits>

namespace hexshape::optimizers {
namespace {

class Lbfgs final : public Optimizer {
 public:
  std::string name() const override { return "lbfgs"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const LbfgsSettings settings = LbfgsSettings::parse(options.settings);
    const int memory = settings.memory;
    const double armijo = settings.armijo;
    const int max_trials = settings.max_line_search;
    const double initial_step = settings.initial_step;

    IterationMonitor monitor(problem, options, name());
    const int n = problem.num_variables();
    Eigen::VectorXd g(n), g_trial(n), d(n), trial(n);
    double f = problem.value_and_gradient(x.data(), g.data());
    if (n == 0) {
      monitor.record(0, x.data(), f, g.data());
      return monitor.finish(Status::kTargetReached, "no element above p: nothing to move", x.data(), f);
    }
    if (auto stop = monitor.record(0, x.data(), f, g.data())) return monitor.finish(*stop, "", x.data(), f);

    // Curvature pairs, oldest first, stored in preallocated slots.
    std::vector<Eigen::VectorXd> s_store(memory, Eigen::VectorXd(n)), y_store(memory, Eigen::VectorXd(n));
    std::vector<double> rho(memory), alpha_h(memory);
    int pairs = 0, newest = -1;

    for (int iteration = 1;; ++iteration) {
      bool steepest = pairs == 0;
      for (int attempt = 0; attempt < 2; ++attempt) {
        // d = -H g by the two-loop recursion, H0 = (s.y / y.y) I.
        d = -g;
        if (!steepest) {
          for (int i = 0; i < pairs; ++i) {
            const int slot = (newest - i + memory) % memory;
            alpha_h[slot] = rho[slot] * s_store[slot].dot(d);
            d -= alpha_h[slot] * y_store[slot];
          }
          d *= s_store[newest].dot(y_store[newest]) / y_store[newest].squaredNorm();
          for (int i = pairs - 1; i >= 0; --i) {
            const int slot = (newest - i + memory) % memory;
            const double beta = rho[slot] * y_store[slot].dot(d);
            d += (alpha_h[slot] - beta) * s_store[slot];
          }
          if (!(g.dot(d) < 0.0)) {
            steepest = true;
            d = -g;
          }
        }
        const double slope = g.dot(d);
        double step = steepest ? initial_step * problem.typical_edge() / (d.cwiseAbs().maxCoeff() + 1e-300) : 1.0;
        const double resolution = 1e-15 * (x.cwiseAbs().maxCoeff() + 1e-300) / (d.cwiseAbs().maxCoeff() + 1e-300);
        bool accepted = false;
        double f_trial = f;
        for (int t = 0; t < max_trials && step > resolution; ++t) {
          trial = x + step * d;
          f_trial = problem.value_and_gradient(trial.data(), g_trial.data());
          if (f_trial < std::numeric_limits<double>::infinity() && f_trial <= f + armijo * step * slope) {
            accepted = true;
            break;
          }
          if (f_trial < std::numeric_limits<double>::infinity()) {
            const double curvature = f_trial - f - slope * step;
            const double next = curvature > 0 ? -slope * step * step / (2.0 * curvature) : 0.5 * step;
            step = std::clamp(next, 0.1 * step, 0.5 * step);
          } else {
            step *= 0.25;
          }
          if (auto stop = monitor.check_limits()) return monitor.finish(*stop, "", x.data(), f);
        }
        if (accepted) {
          // Store the pair s = x_new - x, y = g_new - g when it has positive curvature.
          const int slot = (newest + 1) % memory;
          s_store[slot] = trial - x;
          y_store[slot] = g_trial - g;
          const double sy = s_store[slot].dot(y_store[slot]);
          if (sy > 1e-300) {
            rho[slot] = 1.0 / sy;
            newest = slot;
            pairs = std::min(pairs + 1, memory);
          }
          x.swap(trial);
          g.swap(g_trial);
          f = f_trial;
          break;
        }
        if (steepest) return monitor.finish(Status::kLocalMinimum, "", x.data(), f);
        pairs = 0;
        newest = -1;
        steepest = true;
      }
      if (auto stop = monitor.record(iteration, x.data(), f, g.data())) return monitor.finish(*stop, "", x.data(), f);
    }
  }
};

}  // namespace

std::unique_ptr<Optimizer> make_lbfgs(const std::string&) { return std::make_unique<Lbfgs>(); }

}  // namespace hexshape::optimizers
