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
    Eigen::VectorXd& trial = work.trial;
    double alpha = initial_alpha;
    for (int t = 0; t < options_.max_trials && alpha > resolution; ++t) {
      trial = x + alpha * direction;
      const double f = evaluate(objective, trial, work.trial_gradient);
      ++result.trials;
      if (f < kInf && f <= value + options_.armijo * alpha * slope) {
        result.alpha = alpha;
        result.value = f;
        result.has_gradient = options_.gradient_at_trials;
        if (t == 0) extrapolate(objective, x, direction, work, result);
        if (!options_.gradient_at_trials) trial = x + result.alpha * direction;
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
