// nlopt:<ALGORITHM>: minimizes the Problem's F (paper, Section 3) with any NLopt algorithm, named
// as NLopt names it (LD_LBFGS, LD_MMA, LD_CCSAQ, LD_TNEWTON_PRECOND_RESTART, LD_VAR2, LN_SBPLX,
// LN_NELDERMEAD, LN_BOBYQA, ...; case-insensitive, an optional NLOPT_ prefix is ignored).
//
// The tangle constraint (paper, Section 4: "the location is rejected"). NLopt does not know it.
// At a point where an element that can move is tangled (Problem::value is +infinity) the
// objective returns the finite `barrier_value` (1e25 by default) with a zero gradient:
//   - Luksan's line search (LD_LBFGS, LD_VAR1/2, LD_TNEWTON*) bisects instead of interpolating
//     once f >= 1e20, so it backs off into the feasible set and the method goes on;
//   - MMA and CCSAQ treat the point as non-conservative and shrink the step;
//   - simplex and pattern methods simply reject the vertex.
// With `barrier: "restart"` the first tangled trial point instead stops NLopt (force_stop) and
// NLopt starts again from the best point, losing the quasi-Newton model each time. Measured with
// LD_LBFGS: run to convergence without floor it needs fewer evaluations on perturbed grids, but
// with the paper's floor and target it stalls short of p (gmsh/cube_subdiv, p = 2.4, no culling:
// worst 2.47 after 577 evaluations against 2.40 after 336 with the barrier value), so it is the
// alternative, not the default.
//
// Scaling. Each run of NLopt works on y = (x - x_best) / s, so y = 0 is the best point exactly
// and coordinates NLopt leaves alone stay bit-identical. Luksan's methods try the unit step
// along -grad_y first, which moves the nodes by s^2 |grad_x|; near-degenerate elements give huge
// gradients, and a first step that is still tangled after ten bisections makes L-BFGS give up
// at the start. So s is set per run for that first step to move the fastest node by
// `initial_step` typical edges. Derivative-free methods use s = typical edge (`initial_step`
// is then their first step).
//
// Restarts. A run that ends by NLopt's own convergence test without having met the barrier is
// final (unless the gradient fell by more than 100 during it, see below). After any other end but a stopping test of ours or a limit (a failed line search,
// roundoff, a tangled trial in "restart" mode, convergence after barrier hits), NLopt starts
// again from the best point, with a fresh scale when the run made progress and a 100 times
// shorter first step when it made none (at most 3 such stalls in a row, `max_restarts` in all).
//
// A run also ends after `max_stagnant_evaluations` evaluations in a row without improvement.
//
// Whatever NLopt returns or throws, the result is the best feasible point evaluated.
//
// Trace. NLopt has no iteration callback, so an iteration here is an evaluation that improves on
// the best feasible value so far; each one is recorded through the IterationMonitor (trace row,
// progress, the target p and the other stopping tests, which stop NLopt with force_stop). For
// quasi-Newton methods that is about one row per line search; for simplex methods one row per
// improving vertex.
#include "mesh/error.hpp"
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Derivative-free methods need O(n) evaluations per step (BOBYQA/NEWUOA/COBYLA also O(n^2)
// memory and more work), SLSQP O(n^3) work per step: above this many variables they do not
// finish on a mesh (and cannot be stopped by the time limit while NLopt works between
// evaluations).
constexpr int kMaxSmallProblemVariables = 300;
// Runs in a row that make no progress before giving up (each with a 100 times shorter first step).
constexpr int kMaxStalls = 3;

const char* kExamples = "LD_LBFGS, LD_MMA, LD_CCSAQ, LD_TNEWTON_PRECOND_RESTART, LD_VAR2, LN_SBPLX, LN_NELDERMEAD, LN_BOBYQA";

bool needs_subsidiary(nlopt::algorithm a) {
  return a == nlopt::AUGLAG || a == nlopt::AUGLAG_EQ || a == nlopt::G_MLSL || a == nlopt::G_MLSL_LDS;
}

std::string algorithm_code(nlopt::algorithm a) { return nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)); }

// "LN_..." and "GN_..." use no gradient.
bool derivative_free(const std::string& code) { return code.size() > 1 && code[1] == 'N'; }
// Methods with dense n x n matrices (SLSQP's quasi-Newton Hessian, O(n^3) work per step) or
// O(n) evaluations per step: only for small problems.
bool small_problems_only(const std::string& code) { return derivative_free(code) || code == "LD_SLSQP"; }
bool global(const std::string& code) { return !code.empty() && code[0] == 'G'; }

nlopt::algorithm parse_algorithm(const std::string& text, const std::string& what) {
  std::string code;
  for (char c : text) code += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (code.rfind("NLOPT_", 0) == 0) code = code.substr(6);
  // Matched against NLopt's own names: nlopt_algorithm_from_string returns -1 as an
  // nlopt_algorithm for an unknown name, a value outside the enum (undefined behaviour to use).
  int found = -1;
  for (int i = 0; i < NLOPT_NUM_ALGORITHMS && found < 0; ++i)
    if (code == nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(i))) found = i;
  if (found < 0)
    throw InputError(what + ": unknown NLopt algorithm '" + text + "' (for example: " + kExamples + ")");
  const auto a = static_cast<nlopt_algorithm>(found);
  const std::string description = nlopt_algorithm_name(a);
  if (description.find("NOT COMPILED") != std::string::npos)
    throw InputError(what + ": NLopt algorithm " + code + " is not compiled into this NLopt build");
  return static_cast<nlopt::algorithm>(a);
}

std::set<std::string> all_algorithm_codes() {
  std::set<std::string> codes;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) codes.insert(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)));
  return codes;
}

std::string describe(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval reached";
    case nlopt::MAXTIME_REACHED: return "maxtime reached";
    default: return "result " + std::to_string(static_cast<int>(r));
  }
}

// The objective NLopt sees, in the variables y = (x - origin) / scale of the current run, and
// the best feasible point it has evaluated (in x).
struct Evaluator {
  Evaluator(Problem& p, IterationMonitor& m, double barrier, bool restart)
      : problem(p), monitor(m), barrier_value(barrier), restart_on_tangle(restart) {
    x.resize(p.num_variables());
  }

  Problem& problem;
  IterationMonitor& monitor;
  double barrier_value;
  bool restart_on_tangle;
  nlopt::opt* opt = nullptr;  // the current run
  double scale = 1.0;
  Eigen::VectorXd origin;

  Eigen::VectorXd x;  // scratch: the point in mesh coordinates
  Eigen::VectorXd best_x;
  double best_f = kInf;
  int iteration = 0;
  long stagnant = 0;      // evaluations since the best value last improved
  long max_stagnant = 0;  // stop after this many
  long tangled = 0;       // evaluations at tangled points, all runs
  long run_tangled = 0;   // in the current run
  std::optional<Status> stop;
  bool restart_requested = false;
  bool stagnated = false;

  double evaluate(unsigned n, const double* y, double* grad) {
    if (stop || restart_requested || stagnated) return barrier_value;  // NLopt is already stopping
    if (auto s = monitor.check_limits()) {
      stop = s;
      opt->force_stop();
      return barrier_value;
    }
    for (unsigned i = 0; i < n; ++i) x[i] = origin[i] + scale * y[i];
    const double f = grad ? problem.value_and_gradient(x.data(), grad) : problem.value(x.data());
    if (!(f < best_f) && ++stagnant > max_stagnant) {
      stagnated = true;
      opt->force_stop();
    }
    if (!(f < kInf)) {
      ++tangled;
      ++run_tangled;
      if (grad) std::fill(grad, grad + n, 0.0);
      if (restart_on_tangle) {
        restart_requested = true;
        opt->force_stop();
      }
      return barrier_value;
    }
    if (f < best_f) {
      best_f = f;
      best_x = x;
      stagnant = 0;
      if (auto s = monitor.record(++iteration, x.data(), f, grad)) {
        stop = s;
        opt->force_stop();
      }
    }
    if (grad)
      for (unsigned i = 0; i < n; ++i) grad[i] *= scale;
    return f;
  }

  static double trampoline(unsigned n, const double* y, double* grad, void* data) {
    return static_cast<Evaluator*>(data)->evaluate(n, y, grad);
  }
};

struct RunSettings {
  double xtol_rel, xtol_edge, ftol_rel, ftol_abs, initial_step, bound;
  int vector_storage;
};

// Tolerances in y: NLopt's relative test would apply to the displacement y, so xtol_rel is
// folded into a per-variable absolute tolerance relative to the coordinates at the run's start.
void configure(nlopt::opt& o, const RunSettings& rs, double h, double scale, const Eigen::VectorXd& origin) {
  std::vector<double> xtol(origin.size());
  for (int i = 0; i < origin.size(); ++i) xtol[i] = std::max(rs.xtol_edge * h, rs.xtol_rel * std::abs(origin[i])) / scale;
  o.set_xtol_abs(xtol);
  o.set_ftol_rel(rs.ftol_rel);
  o.set_ftol_abs(rs.ftol_abs);
  o.set_initial_step(rs.initial_step * h / scale);
  if (rs.vector_storage > 0) o.set_vector_storage(static_cast<unsigned>(rs.vector_storage));
}

class NloptOptimizer final : public Optimizer {
 public:
  NloptOptimizer(std::string name, nlopt::algorithm algorithm) : name_(std::move(name)), algorithm_(algorithm) {}
  std::string name() const override { return name_; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const std::string code = algorithm_code(algorithm_);
    const NloptSettings settings = NloptSettings::parse(name_, options.settings);
    RunSettings rs;
    rs.xtol_rel = settings.xtol_rel;
    rs.xtol_edge = settings.xtol_edge;
    rs.ftol_rel = settings.ftol_rel;
    rs.ftol_abs = settings.ftol_abs;
    const int max_evaluations = settings.max_evaluations;
    rs.vector_storage = settings.vector_storage;
    rs.initial_step = settings.initial_step;
    const std::string& barrier = settings.barrier;
    const double barrier_value = settings.barrier_value;
    const int max_restarts = settings.max_restarts;
    const int max_stagnant = settings.max_stagnant_evaluations;
    rs.bound = settings.bound;
    const bool needs_local = needs_subsidiary(algorithm_);
    const std::string& local_code = settings.local_algorithm;
    const int seed = settings.seed;
    const std::optional<nlopt::algorithm> local =
        local_code.empty() ? std::nullopt : std::optional(parse_algorithm(local_code, name_ + " settings.local_algorithm"));
    const bool uses_gradient = !derivative_free(code) && !(needs_local && local && derivative_free(local_code));

    const int n = problem.num_variables();
    const bool small_only = small_problems_only(code) || (local && small_problems_only(local_code));
    if (small_only && n > kMaxSmallProblemVariables)
      throw InputError(name_ + (derivative_free(code) ? " is derivative-free" : " uses dense matrices") +
                       (local && !small_problems_only(code) ? " (through its local algorithm " + local_code + ")" : "") +
                       " and does not scale: the problem has " + std::to_string(n) + " variables (" +
                       std::to_string(problem.num_free_nodes()) + " free nodes), at most " +
                       std::to_string(kMaxSmallProblemVariables) +
                       " are accepted; use a gradient method (nlopt:LD_LBFGS, paper-cg) or cull to fewer nodes");

    IterationMonitor monitor(problem, options, name_);
    Eigen::VectorXd g(n);
    const double f0 = uses_gradient ? problem.value_and_gradient(x.data(), g.data()) : problem.value(x.data());
    const double* g0 = uses_gradient ? g.data() : nullptr;
    if (auto end = monitor.start(x.data(), f0, g0)) return *end;

    nlopt::srand(static_cast<unsigned long>(seed));
    const double h = problem.typical_edge();
    const Eigen::VectorXd x0 = x;
    Evaluator ev(problem, monitor, barrier_value, barrier == "restart");
    ev.best_x = x;
    ev.best_f = f0;
    ev.max_stagnant = max_stagnant > 0 ? max_stagnant : 1000 + 10L * n;
    long evaluation_cap = max_evaluations;
    if (options.max_evaluations > 0)
      evaluation_cap = evaluation_cap > 0 ? std::min(evaluation_cap, options.max_evaluations) : options.max_evaluations;

    std::vector<double> y(n), lo, hi;
    Status status = Status::kFailed;
    std::string outcome;
    int restarts = 0, stalls = 0;
    bool have_gradient = uses_gradient;  // g holds the gradient at best_x
    const long start_evaluations = problem.evaluations();
    // Scaling: NLopt works on y = (x - best) / scale, so y = 0 is the best point exactly and a
    // coordinate NLopt leaves alone stays bit-identical. Gradient methods take a first step of
    // length about |grad_y| = scale^2 |grad_x| (Luksan's methods try the unit step first), so
    // scale is chosen for that first step to move the fastest node by initial_step typical edges,
    // 100 times shorter for each run in a row that made no progress. Derivative-free methods work
    // in units of the typical edge.
    auto scale_at_best = [&] {
      if (!uses_gradient) return h;
      if (!have_gradient) {
        problem.value_and_gradient(ev.best_x.data(), g.data());
        have_gradient = true;
      }
      const double gmax = g.cwiseAbs().maxCoeff();
      const double step = rs.initial_step * h * std::pow(1e-2, stalls);
      return gmax > 0.0 && std::isfinite(gmax) ? std::sqrt(step / gmax) : h;
    };
    for (;;) {
      const double scale = scale_at_best();
      ev.scale = scale;
      ev.origin = ev.best_x;
      nlopt::opt opt(algorithm_, static_cast<unsigned>(n));
      ev.opt = &opt;
      opt.set_min_objective(Evaluator::trampoline, &ev);
      configure(opt, rs, h, scale, ev.origin);
      if (rs.bound > 0.0) {
        lo.resize(n);
        hi.resize(n);
        for (int i = 0; i < n; ++i) {
          lo[i] = (x0[i] - rs.bound * h - ev.origin[i]) / scale;
          hi[i] = (x0[i] + rs.bound * h - ev.origin[i]) / scale;
        }
        opt.set_lower_bounds(lo);
        opt.set_upper_bounds(hi);
      }
      if (local) {
        nlopt::opt sub(*local, static_cast<unsigned>(n));
        configure(sub, rs, h, scale, ev.origin);
        opt.set_local_optimizer(sub);
      }
      if (std::isfinite(options.time_limit)) {
        const double left = options.time_limit - monitor.elapsed();
        if (!(left > 0.0)) {
          status = Status::kTimeLimit;
          break;
        }
        opt.set_maxtime(left);
      }
      if (evaluation_cap > 0) {
        const long left = evaluation_cap - (problem.evaluations() - start_evaluations);
        if (left <= 0) {
          status = Status::kEvaluationLimit;
          break;
        }
        opt.set_maxeval(static_cast<int>(std::min<long>(left, std::numeric_limits<int>::max())));
      }
      std::fill(y.begin(), y.end(), 0.0);
      const double run_start = ev.best_f;
      ev.run_tangled = 0;
      ev.restart_requested = false;

      std::optional<nlopt::result> result;
      bool roundoff = false, failed = false;
      outcome.clear();
      try {
        double fopt = 0.0;
        result = opt.optimize(y, fopt);
      } catch (const nlopt::forced_stop&) {
      } catch (const nlopt::roundoff_limited&) {
        roundoff = true;
      } catch (const std::bad_alloc&) {
        throw;
      } catch (const std::exception& e) {
        failed = true;
        outcome = std::string("NLopt failed: ") + e.what();
      }
      ev.opt = nullptr;
      if (ev.stop) {
        status = *ev.stop;
        break;
      }
      if (ev.stagnated) {
        status = Status::kLocalMinimum;
        outcome = "no progress in " + std::to_string(ev.max_stagnant) + " evaluations in a row";
        break;
      }
      if (result == nlopt::MAXTIME_REACHED) {
        status = Status::kTimeLimit;
        break;
      }
      if (result == nlopt::MAXEVAL_REACHED) {
        status = Status::kEvaluationLimit;
        break;
      }
      const bool converged = result.has_value();  // success, stopval, ftol or xtol
      if (converged) {
        status = Status::kConverged;
        outcome = "NLopt: " + describe(*result);
      } else if (roundoff) {
        status = Status::kLocalMinimum;
        outcome = "NLopt: roundoff-limited, no further progress";
      } else if (failed) {
        status = Status::kFailed;
      } else if (ev.restart_requested) {
        status = Status::kLocalMinimum;
        outcome = "NLopt stopped at a tangled trial point";
      }
      // A clean convergence (no barrier met) is final unless the gradient fell so much during
      // the run that the scale would now be 10 times larger: Luksan's gradient test
      // (|grad_y| <= 1e-8) then stopped relative to the old, larger gradient. Anything else is
      // worth another run from the best point, with a fresh scale after progress and a shorter
      // first step after none (at most kMaxStalls times in a row).
      const bool progress = ev.best_f < run_start;
      if (restarts >= max_restarts) break;
      if (converged && ev.run_tangled == 0 && !ev.restart_requested) {
        if (!progress || !uses_gradient) break;
        stalls = 0;
        have_gradient = false;
        if (!(scale_at_best() > 10.0 * scale)) break;
      } else if (progress) {
        stalls = 0;
        have_gradient = false;
      } else if (++stalls > kMaxStalls) {
        break;
      }
      ++restarts;
    }

    x = ev.best_x;
    std::string reason = outcome.empty() ? IterationMonitor::describe(status) : outcome;
    reason += "; " + std::to_string(restarts) + " restarts, " + std::to_string(ev.tangled) +
              " evaluations at tangled points (barrier)";
    return monitor.finish(status, reason, x.data(), ev.best_f);
  }

 private:
  std::string name_;
  nlopt::algorithm algorithm_;
};

// The algorithm named after the colon of "nlopt:<ALGORITHM>".
nlopt::algorithm algorithm_of(const std::string& name) {
  const auto colon = name.find(':');
  const std::string algorithm = colon == std::string::npos ? "" : name.substr(colon + 1);
  if (algorithm.empty())
    throw InputError("optimizer '" + name + "': name an NLopt algorithm after the colon (for example: " + kExamples + ")");
  return parse_algorithm(algorithm, "optimizer '" + name + "'");
}

}  // namespace

template <class Self, class V>
void NloptSettings::fields(Self& s, V& v) {
  v.field("xtol_rel", s.xtol_rel, 0.0, 1.0);
  // Step tolerances: relative to the coordinates (NLopt's xtol_rel) and absolute, as a fraction
  // of the typical edge (coordinates may sit far from 0).
  v.field("xtol_edge", s.xtol_edge, 0.0, 1.0);
  v.field("ftol_rel", s.ftol_rel, 0.0, 1.0);
  v.field("ftol_abs", s.ftol_abs, 0.0, 1e300);
  v.field("max_evaluations", s.max_evaluations, 0, std::numeric_limits<int>::max());
  v.field("vector_storage", s.vector_storage, 0, 100000);
  // Length of the first step, as a fraction of the typical edge (see the scaling above).
  v.field("initial_step", s.initial_step, 1e-12, 10.0);
  v.field("barrier", s.barrier, {"value", "restart"});
  v.field("barrier_value", s.barrier_value, 1e-300, 1e300);
  v.field("max_restarts", s.max_restarts, 0, 1000000);
  // Stop when this many evaluations in a row do not improve the best value (0: 1000 + 10 n).
  // NLopt's relative tests never fire when F reaches 0 exactly, and MMA/CCSA can go on
  // evaluating rejected trial points indefinitely.
  v.field("max_stagnant_evaluations", s.max_stagnant_evaluations, 0, std::numeric_limits<int>::max());
  // Box around the start, in typical edges (0: unbounded). Global algorithms need one.
  v.field("bound", s.bound, 0.0, 1e6);
  static const std::set<std::string> local_codes = [] {
    auto codes = all_algorithm_codes();
    codes.insert("");
    return codes;
  }();
  v.field("local_algorithm", s.local_algorithm, local_codes);
  v.field("seed", s.seed, 0, std::numeric_limits<int>::max());
}

NloptSettings NloptSettings::defaults_for(const std::string& name) {
  const nlopt::algorithm a = algorithm_of(name);
  NloptSettings s;
  s.optimizer = name;
  s.algorithm = algorithm_code(a);
  s.bound = global(s.algorithm) ? 0.5 : 0.0;
  s.local_algorithm = needs_subsidiary(a) ? "LD_LBFGS" : "";
  return s;
}

NloptSettings NloptSettings::parse(const std::string& name, const nlohmann::json& settings) {
  return parse_settings<NloptSettings>(settings, name, defaults_for(name));
}

bool NloptSettings::IsValid(std::string* why) const {
  if (!check_fields(*this, why)) return false;
  if (global(algorithm) && !(bound > 0.0)) {
    if (why) *why = optimizer + ": a global algorithm needs settings.bound > 0 (a box around the start)";
    return false;
  }
  return true;
}

std::unique_ptr<Optimizer> make_nlopt(const std::string& name) {
  return std::make_unique<NloptOptimizer>(name, algorithm_of(name));
}

}  // namespace hexshape::optimizers
