#include "optimizers/line_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class FeasibleArmijo final : public LineSearch {
 public:
  explicit FeasibleArmijo(const LineSearchOptions& options) : options_(options) {}

  void reserve(LineSearchWorkspace& work, int n) const override {
    work.trial.resize(n);
    if (options_.model_step) return;  // trial_gradient: the minimizer lends its g_prev
    if (!options_.gradient_at_trials) return;
    work.trial_gradient.resize(n);
    if (options_.max_extrapolations == 0) return;
    work.best.resize(n);
    work.best_gradient.resize(n);
  }

  LineSearchResult search(Objective& objective, const Eigen::VectorXd& x, double value, const Eigen::VectorXd& gradient,
                          const Eigen::VectorXd& direction, double initial_alpha, LineSearchWorkspace& work,
                          const std::function<bool()>& abort) override {
    LineSearchResult result;
    result.value = value;
    const Reduction& reduce = objective.reduction();
    const double slope = reduce.dot(gradient, direction);
    if (!(slope < 0.0) || !(initial_alpha > 0.0)) return result;
    // Below this step the trial point equals x to rounding.
    double resolution = 0.0;
    if (options_.stop_at_resolution) {
      double largest[2] = {x.size() > 0 ? x.cwiseAbs().maxCoeff() : 0.0,
                           direction.size() > 0 ? direction.cwiseAbs().maxCoeff() : 0.0};
      reduce.max(largest, 2);
      resolution = 1e-15 * (largest[0] + 1e-300) / (largest[1] + 1e-300);
    }
    if (options_.model_step && trust_model_)
      return search_model(objective, x, value, direction, initial_alpha, slope, resolution, work, abort);
    Eigen::VectorXd& trial = work.trial;
    double alpha = initial_alpha;
    double first_alpha = 0.0, first_value = kInf;  // model_step: the first finite trial
    for (int t = 0; t < options_.max_trials && alpha > resolution; ++t) {
      trial = x + alpha * direction;
      const double f = evaluate(objective, trial, work.trial_gradient);
      ++result.trials;
      if (f < kInf && first_alpha == 0.0) first_alpha = alpha, first_value = f;
      if (f < kInf && f <= value + options_.armijo * alpha * slope) {
        result.alpha = alpha;
        result.value = f;
        result.has_gradient = options_.gradient_at_trials;
        if (t == 0) extrapolate(objective, x, direction, work, result);
        if (!options_.gradient_at_trials) trial = x + result.alpha * direction;
        if (options_.model_step) {
          // Trust the model again when its step from the first finite trial is within a factor
          // 2 of the step found here (which is within a factor 2 of the line's minimum).
          const double curvature = first_value - value - slope * first_alpha;
          const double m = curvature > 0 ? -slope * first_alpha * first_alpha / (2.0 * curvature) : kInf;
          trust_model_ = m >= 0.5 * result.alpha && m <= 2.0 * result.alpha;
        }
        return result;
      }
      double next;
      if (f < kInf && options_.interpolate) {
        // Minimizer of the quadratic through F(0), F'(0) and F(alpha), kept within [0.1, 0.5] alpha.
        const double curvature = f - value - slope * alpha;
        if (!(result.model_decrease < kInf) && curvature > 0)
          result.model_decrease = slope * slope * alpha * alpha / (4.0 * curvature);
        next = curvature > 0 ? -slope * alpha * alpha / (2.0 * curvature) : 0.5 * alpha;
        next = std::clamp(next, 0.1 * alpha, 0.5 * alpha);
      } else if (f < kInf) {
        next = 0.5 * alpha;
      } else {
        next = options_.infeasible_factor * alpha;  // tangled: back off quickly
      }
      alpha = next;
      if (abort && abort()) {
        result.aborted = true;
        break;
      }
    }
    result.alpha = 0.0;
    result.value = value;
    result.has_gradient = false;
    return result;
  }

 private:
  // An extrapolation multiplies the step by this (a value-only trial).
  static constexpr double kModelGrowth = 4.0;
  // The step evaluated with its gradient is kept when it lowers F by at least this share of the
  // best value-only trial's decrease (a gradient evaluation saved against a little less decrease).
  static constexpr double kCandidateShare = 0.5;

  // The model step (LineSearchOptions::model_step). With phi(a) = F(x + a d), phi(0) = F and
  // phi'(0) = g.d < 0, every finite value-only trial phi(a) gives the quadratic through phi(0),
  // phi'(0), phi(a), whose minimizer is m = -phi'(0) a^2 / (2 (phi(a) - phi(0) - phi'(0) a))
  // (+infinity when that curvature is not positive). `upper` is the shortest step known to be
  // tangled or past the minimum (no better than the best Armijo point). The value-only trials:
  //   - tangled (+infinity): upper = a; with an Armijo point b already, the step to take is
  //     sqrt(b a); else a *= infeasible_factor and try again;
  //   - a new best Armijo point b = a: while m > 4 a (the line is flatter than the model said)
  //     and 4 a < upper, try 4 a (at most max_extrapolations times); else the step to take is m,
  //     kept in [a/4, 4a] and below sqrt(a upper);
  //   - not better than b (an extrapolation went past the minimum): the vertex of the parabola
  //     through phi(0), phi(b), phi(a), kept in [0.1 a, 0.9 a];
  //   - no Armijo point yet (the first finite trial is too long): m kept in [0.1 a, 0.5 a].
  // That step is evaluated with its gradient and kept when it meets Armijo and lowers F by at
  // least half as much as b (then one F and one F + g per iteration, no second evaluation of the
  // accepted point); else b is accepted (the minimizer evaluates its gradient), or without b the
  // search backtracks from the step with value-only trials as the paper's does. After a rejected
  // step the model is not trusted: the next searches are the paper's (which doubles an accepted
  // first trial: far from the optimum, near-degenerate cells make F along d far from a
  // quadratic, and the long steps the doubling finds lower F more), until the model's step from
  // one's first finite trial lies within a factor 2 of the step it found. A tangled point is
  // never accepted.
  LineSearchResult search_model(Objective& objective, const Eigen::VectorXd& x, double value,
                                const Eigen::VectorXd& direction, double initial_alpha, double slope, double resolution,
                                LineSearchWorkspace& work, const std::function<bool()>& abort) {
    LineSearchResult result;
    result.value = value;
    const auto armijo = [&](double a, double f) { return f < kInf && f <= value + options_.armijo * a * slope; };
    const auto model_minimum = [&](double a, double f) {
      const double curvature = f - value - slope * a;
      if (!(result.model_decrease < kInf) && curvature > 0 && !armijo(a, f))
        result.model_decrease = slope * slope * a * a / (4.0 * curvature);
      return curvature > 0 ? -slope * a * a / (2.0 * curvature) : kInf;
    };
    const auto value_at = [&](double a) {
      work.trial = x + a * direction;
      ++result.trials;
      return objective.value(work.trial.data());
    };
    double best_alpha = 0.0, best_value = value;  // the best Armijo point of the value-only trials
    double upper = kInf;
    double step = 0.0;  // the step the model proposes
    int extrapolations = 0;
    double alpha = initial_alpha;
    while (result.trials < options_.max_trials && alpha > resolution) {
      const double f = value_at(alpha);
      if (!(f < kInf)) {
        upper = alpha;
        if (best_alpha > 0.0) {
          step = std::sqrt(best_alpha * alpha);
          break;
        }
        alpha *= options_.infeasible_factor;
        if (abort && abort()) return aborted(result, value);
        continue;
      }
      const double m = model_minimum(alpha, f);
      if (armijo(alpha, f) && f < best_value) {
        best_alpha = alpha;
        best_value = f;
        if (m > kModelGrowth * alpha && kModelGrowth * alpha < upper && extrapolations < options_.max_extrapolations) {
          ++extrapolations;
          alpha *= kModelGrowth;
          continue;
        }
        step = std::clamp(m, alpha / kModelGrowth, kModelGrowth * alpha);
        if (upper < kInf) step = std::min(step, std::sqrt(alpha * upper));
        break;
      }
      upper = std::min(upper, alpha);
      step = best_alpha > 0.0
                 ? std::clamp(parabola_vertex(value, best_alpha, best_value, alpha, f), 0.1 * alpha, 0.9 * alpha)
                 : std::clamp(m, 0.1 * alpha, 0.5 * alpha);
      break;
    }
    if (step > 0.0 && result.trials < options_.max_trials) {
      work.trial = x + step * direction;
      work.trial_gradient.resize(x.size());
      const double f = objective.value_and_gradient(work.trial.data(), work.trial_gradient.data());
      ++result.trials;
      if (armijo(step, f) && (best_alpha == 0.0 || f - value <= kCandidateShare * (best_value - value))) {
        result.alpha = step;
        result.value = f;
        result.has_gradient = true;
        return result;
      }
      trust_model_ = false;
      if (best_alpha == 0.0) {
        // Backtrack from the step, value only, as the paper's search does.
        alpha = f < kInf ? std::clamp(model_minimum(step, f), 0.1 * step, 0.5 * step) : options_.infeasible_factor * step;
        if (abort && abort()) return aborted(result, value);
        while (result.trials < options_.max_trials && alpha > resolution) {
          const double fa = value_at(alpha);
          if (armijo(alpha, fa)) {
            best_alpha = alpha;
            best_value = fa;
            break;
          }
          alpha = fa < kInf ? std::clamp(model_minimum(alpha, fa), 0.1 * alpha, 0.5 * alpha)
                            : options_.infeasible_factor * alpha;
          if (abort && abort()) return aborted(result, value);
        }
      }
    }
    if (best_alpha == 0.0) return result;  // alpha 0: no acceptable step
    work.trial = x + best_alpha * direction;
    result.alpha = best_alpha;
    result.value = best_value;
    result.has_gradient = false;
    return result;
  }

  // The vertex of the parabola through (0, f0), (b, fb), (a, fa), 0 < b < a, fb < f0, fb <= fa.
  static double parabola_vertex(double f0, double b, double fb, double a, double fa) {
    const double p = b * (fb - fa), q = (b - a) * (fb - f0);
    const double denominator = p - q;
    if (!(denominator != 0.0)) return b;
    return b - 0.5 * (b * p - (b - a) * q) / denominator;
  }

  static LineSearchResult aborted(LineSearchResult result, double value) {
    result.aborted = true;
    result.alpha = 0.0;
    result.value = value;
    result.has_gradient = false;
    return result;
  }

  double evaluate(Objective& objective, const Eigen::VectorXd& point, Eigen::VectorXd& g) const {
    return options_.gradient_at_trials ? objective.value_and_gradient(point.data(), g.data())
                                       : objective.value(point.data());
  }

  // Accepted at once: the step may be too short; extend while F keeps going down.
  void extrapolate(Objective& objective, const Eigen::VectorXd& x, const Eigen::VectorXd& direction,
                   LineSearchWorkspace& work, LineSearchResult& result) const {
    Eigen::VectorXd& point = options_.gradient_at_trials ? work.best : work.trial;
    for (int e = 0; e < options_.max_extrapolations; ++e) {
      const double longer = 2.0 * result.alpha;
      point = x + longer * direction;
      const double f = evaluate(objective, point, work.best_gradient);
      ++result.trials;
      if (!(f < result.value)) break;
      result.alpha = longer;
      result.value = f;
      if (options_.gradient_at_trials) {
        work.trial.swap(work.best);
        work.trial_gradient.swap(work.best_gradient);
      }
    }
  }

  LineSearchOptions options_;
  // model_step: whether the model's step is evaluated with its gradient at once (it was kept the
  // last time it was tried), or by value first.
  bool trust_model_ = true;
};

class StrongWolfe final : public LineSearch {
 public:
  explicit StrongWolfe(const LineSearchOptions& options) : options_(options) {}

  void reserve(LineSearchWorkspace& work, int n) const override {
    work.trial.resize(n);
    work.trial_gradient.resize(n);
    work.best.resize(n);
    work.best_gradient.resize(n);
  }

  LineSearchResult search(Objective& objective, const Eigen::VectorXd& x, double value, const Eigen::VectorXd& gradient,
                          const Eigen::VectorXd& direction, double initial_alpha, LineSearchWorkspace& work,
                          const std::function<bool()>& abort) override {
    Run run{options_, objective, x, direction, value, objective.reduction().dot(gradient, direction), work, abort};
    LineSearchResult result;
    const Point p = run.bracket(initial_alpha, result.curvature_met);
    result.alpha = p.a;
    result.value = p.a == 0.0 ? value : p.f;
    result.trials = run.trials;
    result.has_gradient = p.a != 0.0;
    result.aborted = run.aborted;
    if (p.a == 0.0) result.curvature_met = false;
    return result;
  }

 private:
  struct Point {
    double a, f, slope;
  };

  struct Run {
    const LineSearchOptions& options;
    Objective& objective;
    const Eigen::VectorXd& x;
    const Eigen::VectorXd& d;
    double f0, slope0;
    LineSearchWorkspace& work;  // trial / trial_gradient: the last evaluation; best / best_gradient: the best Armijo point
    const std::function<bool()>& abort;
    int trials = 0;
    bool aborted = false;
    Point best{0.0, 0.0, 0.0};

    bool out_of_budget() {
      if (trials >= options.max_trials) return true;
      if (trials > 0 && abort && abort()) aborted = true;
      return aborted;
    }
    Point evaluate(double a) {
      work.trial = x + a * d;
      const double f = objective.value_and_gradient(work.trial.data(), work.trial_gradient.data());
      ++trials;
      // Every process evaluates the same trials, so the reduction is taken whether or not f is finite.
      const double slope = objective.reduction().dot(work.trial_gradient, d);
      return {a, f, std::isfinite(f) ? slope : std::numeric_limits<double>::quiet_NaN()};
    }
    bool sufficient(const Point& p) const { return std::isfinite(p.f) && p.f <= f0 + options.armijo * p.a * slope0; }
    bool curvature(const Point& p) const { return std::abs(p.slope) <= -options.curvature * slope0; }
    void remember(const Point& p) {
      if (sufficient(p) && (best.a == 0.0 || p.f < best.f)) {
        best = p;
        work.best = work.trial;
        work.best_gradient = work.trial_gradient;
      }
    }

    // Alg. 3.5: double the step until it brackets a point that satisfies both conditions.
    Point bracket(double a, bool& wolfe) {
      wolfe = false;
      best = {0.0, f0, slope0};
      Point previous{0.0, f0, slope0};
      for (int i = 0; !out_of_budget(); ++i) {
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

    // Alg. 3.6: lo satisfies Armijo and has the lower F; the minimizer lies between lo and hi.
    Point zoom(Point lo, Point hi, bool& wolfe) {
      while (!out_of_budget()) {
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

    // The best Armijo point seen (a = 0: none), moved into trial / trial_gradient.
    Point fallback() {
      if (best.a == 0.0) return best;
      work.trial = work.best;
      work.trial_gradient = work.best_gradient;
      return best;
    }
  };

  LineSearchOptions options_;
};

}  // namespace

std::string to_string(LineSearchType t) {
  switch (t) {
    case LineSearchType::kFeasibleArmijo: return "feasible-armijo";
    case LineSearchType::kStrongWolfe: return "strong-wolfe";
  }
  return "unknown";
}

bool LineSearchOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "line search: " + why;
    return false;
  };
  if (!(armijo > 0.0 && armijo < 0.5)) return fail("armijo must be in (0, 0.5)");
  if (type == LineSearchType::kStrongWolfe && !(curvature > armijo && curvature < 1.0))
    return fail("curvature must be in (armijo, 1)");
  if (max_trials < 1) return fail("max_trials must be >= 1");
  if (max_extrapolations < 0) return fail("max_extrapolations must be >= 0");
  if (!(infeasible_factor > 0.0 && infeasible_factor < 1.0)) return fail("infeasible_factor must be in (0, 1)");
  return true;
}

std::unique_ptr<LineSearch> make_line_search(const LineSearchOptions& options) {
  if (options.type == LineSearchType::kStrongWolfe) return std::make_unique<StrongWolfe>(options);
  return std::make_unique<FeasibleArmijo>(options);
}

}  // namespace hexshape::optimizers
