#include "optimizers/untangle_lbfgs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hexshape::optimizers {
namespace {

constexpr double kArmijo = 1e-4;
constexpr double kCurvature = 0.9;

struct LineSearch {
  UntangleProblem& problem;
  const Eigen::VectorXd& x;
  const Eigen::VectorXd& d;
  double f0, slope0;
  int max_trials;
  Eigen::VectorXd& trial;    // x + a d at the last evaluation
  Eigen::VectorXd& g_trial;  // its gradient
  Eigen::VectorXd& x_best;   // the best Armijo point seen, for when Wolfe cannot be met
  Eigen::VectorXd& g_best;
  int trials = 0;

  struct Point {
    double a, f, slope;
  };

  Point evaluate(double a) {
    trial = x + a * d;
    const double f = problem.value_and_gradient(trial.data(), g_trial.data());
    ++trials;
    return {a, f, std::isfinite(f) ? g_trial.dot(d) : std::numeric_limits<double>::quiet_NaN()};
  }
  bool sufficient(const Point& p) const { return std::isfinite(p.f) && p.f <= f0 + kArmijo * p.a * slope0; }
  bool curvature(const Point& p) const { return std::abs(p.slope) <= -kCurvature * slope0; }

  Point best{0.0, 0.0, 0.0};
  void remember(const Point& p) {
    if (sufficient(p) && (best.a == 0.0 || p.f < best.f)) {
      best = p;
      x_best = trial;
      g_best = g_trial;
    }
  }

  // The accepted step (a = 0: none), left in trial / g_trial. `wolfe` says whether the
  // curvature condition holds there.
  Point run(double a, bool& wolfe) {
    wolfe = false;
    best = {0.0, f0, slope0};
    Point previous{0.0, f0, slope0};
    for (int i = 0; trials < max_trials; ++i) {
      const Point p = evaluate(a);
      remember(p);
      if (!sufficient(p) || (i > 0 && p.f >= previous.f)) return zoom(previous, p, wolfe);
      if (curvature(p)) {
        wolfe = true;
        return p;
      }
      if (p.slope >= 0.0) return zoom(p, previous, wolfe);
      previous = p;
      a *= 2.0;
    }
    return fallback();
  }

  // Nocedal and Wright Alg. 3.6: lo satisfies Armijo and has the lower F; the minimizer lies
  // between lo and hi.
  Point zoom(Point lo, Point hi, bool& wolfe) {
    while (trials < max_trials) {
      const double width = hi.a - lo.a;
      double a;
      if (std::isfinite(hi.f)) {
        // Minimizer of the quadratic through F(lo), F'(lo) and F(hi).
        const double denom = 2.0 * (hi.f - lo.f - lo.slope * width);
        a = denom > 0.0 ? lo.a - lo.slope * width * width / denom : lo.a + 0.5 * width;
      } else {
        a = lo.a + 0.25 * width;
      }
      const double lo_edge = std::min(lo.a, hi.a), hi_edge = std::max(lo.a, hi.a);
      const double margin = 0.1 * (hi_edge - lo_edge);
      a = std::clamp(a, lo_edge + margin, hi_edge - margin);
      if (!(hi_edge - lo_edge > 1e-14 * std::max(hi_edge, 1e-300))) break;
      const Point p = evaluate(a);
      remember(p);
      if (!sufficient(p) || p.f >= lo.f) {
        hi = p;
        continue;
      }
      if (curvature(p)) {
        wolfe = true;
        return p;
      }
      if (p.slope * (hi.a - lo.a) >= 0.0) hi = lo;
      lo = p;
    }
    return fallback();
  }

  Point fallback() {
    if (best.a == 0.0) return best;
    trial = x_best;
    g_trial = g_best;
    return best;
  }
};

}  // namespace

LbfgsResult minimize_lbfgs(UntangleProblem& problem, Eigen::VectorXd& x, const LbfgsOptions& options,
                           const LbfgsCallback& after_iteration) {
  LbfgsResult result;
  const int n = problem.num_variables();
  const int m = std::max(1, options.memory);
  Eigen::VectorXd g(n), d(n), trial(n), g_trial(n), x_best(n), g_best(n), step_s(n), step_y(n);
  Eigen::MatrixXd s(n, m), y(n, m);
  std::vector<double> rho(m), alpha(m);
  int stored = 0, newest = -1;

  double f = problem.value_and_gradient(x.data(), g.data());
  result.objective = f;
  if (n == 0 || f == 0.0) {
    result.stop = LbfgsStop::kConverged;
    return result;
  }
  double gamma = 0.0;  // initial inverse Hessian scale; 0 until the first update
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // Two-loop recursion: d = -H g.
    d = -g;
    for (int i = 0; i < stored; ++i) {
      const int j = (newest - i + m) % m;
      alpha[j] = rho[j] * s.col(j).dot(d);
      d -= alpha[j] * y.col(j);
    }
    if (stored > 0) d *= gamma;
    for (int i = stored - 1; i >= 0; --i) {
      const int j = (newest - i + m) % m;
      const double b = rho[j] * y.col(j).dot(d);
      d += (alpha[j] - b) * s.col(j);
    }
    double slope = g.dot(d);
    if (!(slope < 0.0)) {
      stored = 0;
      d = -g;
      slope = g.dot(d);
      if (!(slope < 0.0)) {
        result.stop = LbfgsStop::kConverged;
        return result;
      }
    }
    const double step_scale = options.first_step * problem.typical_edge() / (d.cwiseAbs().maxCoeff() + 1e-300);
    double a0 = stored > 0 ? 1.0 : step_scale;
    LineSearch search{problem, x, d, f, slope, options.max_line_search, trial, g_trial, x_best, g_best};
    bool wolfe = false;
    LineSearch::Point step = search.run(a0, wolfe);
    if (step.a == 0.0 && stored > 0) {
      // The quasi-Newton direction failed: restart from steepest descent once.
      stored = 0;
      d = -g;
      slope = g.dot(d);
      LineSearch retry{problem, x, d, f, slope, options.max_line_search, trial, g_trial, x_best, g_best};
      step = retry.run(options.first_step * problem.typical_edge() / (d.cwiseAbs().maxCoeff() + 1e-300), wolfe);
    }
    if (step.a == 0.0) {
      result.stop = LbfgsStop::kNoDescent;
      return result;
    }
    const double previous = f;
    // The line search leaves x + a d and its gradient in trial / g_trial.
    step_s = trial - x;
    step_y = g_trial - g;
    const double sy = step_s.dot(step_y);
    if (wolfe && sy > 1e-12 * step_s.norm() * step_y.norm()) {
      const int j = (newest + 1) % m;
      s.col(j) = step_s;
      y.col(j) = step_y;
      rho[j] = 1.0 / sy;
      gamma = sy / step_y.squaredNorm();
      newest = j;
      stored = std::min(stored + 1, m);
    }
    x = trial;
    g = g_trial;
    f = step.f;
    result.iterations = iteration;
    result.objective = f;
    if (after_iteration && after_iteration(iteration, x, f)) {
      result.stop = LbfgsStop::kCallback;
      return result;
    }
    if (f == 0.0 || previous - f <= options.relative_decrease * std::abs(f)) {
      result.stop = LbfgsStop::kConverged;
      return result;
    }
  }
  result.stop = LbfgsStop::kIterationLimit;
  return result;
}

}  // namespace hexshape::optimizers
