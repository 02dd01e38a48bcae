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
// NLopt starts again from the best point; this is kept for comparison (it loses the quasi-Newton
// model at every tangled trial and may repeat the same rejected first step, so it is not the
// default).
//
// Restarts. When a run ends for any reason but a stopping test of ours or a limit, and it improved
// on the value it started from, and either NLopt did not report convergence or the run met the
// barrier, NLopt starts again from the best point (at most `max_restarts` times): a line search
// that gave up against the barrier then gets a fresh model.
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
#include "optimizers/settings.hpp"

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
// Derivative-free methods need O(n) to O(n^2) evaluations per step (and BOBYQA/NEWUOA O(n^2)
// memory): above this many variables they do not finish on a mesh.
constexpr int kMaxDerivativeFreeVariables = 300;

const char* kExamples = "LD_LBFGS, LD_MMA, LD_CCSAQ, LD_TNEWTON_PRECOND_RESTART, LD_VAR2, LN_SBPLX, LN_NELDERMEAD, LN_BOBYQA";

bool needs_subsidiary(nlopt::algorithm a) {
  return a == nlopt::AUGLAG || a == nlopt::AUGLAG_EQ || a == nlopt::G_MLSL || a == nlopt::G_MLSL_LDS;
}

std::string algorithm_code(nlopt::algorithm a) { return nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)); }

// "LN_..." and "GN_..." use no gradient.
bool derivative_free(const std::string& code) { return code.size() > 1 && code[1] == 'N'; }
bool global(const std::string& code) { return !code.empty() && code[0] == 'G'; }

nlopt::algorithm parse_algorithm(const std::string& text, const std::string& what) {
  std::string code;
  for (char c : text) code += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (code.rfind("NLOPT_", 0) == 0) code = code.substr(6);
  const nlopt_algorithm a = nlopt_algorithm_from_string(code.c_str());
  if (a < 0 || a >= NLOPT_NUM_ALGORITHMS)
    throw InputError(what + ": unknown NLopt algorithm '" + text + "' (for example: " + kExamples + ")");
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

// The objective NLopt sees, and the best feasible point it has evaluated.
struct Evaluator {
  Evaluator(Problem& p, IterationMonitor& m, nlopt::opt& o, double barrier, bool restart)
      : problem(p), monitor(m), opt(o), barrier_value(barrier), restart_on_tangle(restart) {}

  Problem& problem;
  IterationMonitor& monitor;
  nlopt::opt& opt;
  double barrier_value;
  bool restart_on_tangle;

  Eigen::VectorXd best_x;
  double best_f = kInf;
  int iteration = 0;
  long tangled = 0;      // evaluations at tangled points, all runs
  long run_tangled = 0;  // in the current run
  std::optional<Status> stop;
  bool restart_requested = false;

  double evaluate(unsigned n, const double* x, double* grad) {
    if (stop || restart_requested) return barrier_value;  // NLopt is already stopping
    if (auto s = monitor.check_limits()) {
      stop = s;
      opt.force_stop();
      return barrier_value;
    }
    const double f = grad ? problem.value_and_gradient(x, grad) : problem.value(x);
    if (!(f < kInf)) {
      ++tangled;
      ++run_tangled;
      if (grad) std::fill(grad, grad + n, 0.0);
      if (restart_on_tangle) {
        restart_requested = true;
        opt.force_stop();
      }
      return barrier_value;
    }
    if (f < best_f) {
      best_f = f;
      std::copy(x, x + n, best_x.data());
      if (auto s = monitor.record(++iteration, x, f, grad)) {
        stop = s;
        opt.force_stop();
      }
    }
    return f;
  }

  static double trampoline(unsigned n, const double* x, double* grad, void* data) {
    return static_cast<Evaluator*>(data)->evaluate(n, x, grad);
  }
};

class NloptOptimizer final : public Optimizer {
 public:
  NloptOptimizer(std::string name, nlopt::algorithm algorithm) : name_(std::move(name)), algorithm_(algorithm) {}
  std::string name() const override { return name_; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const std::string code = algorithm_code(algorithm_);
    SettingsReader settings(options.settings, name_);
    const double xtol_rel = settings.number("xtol_rel", 0.0, 0.0, 1.0);
    // Absolute step tolerance as a fraction of the typical edge (coordinates may sit far from 0).
    const double xtol_edge = settings.number("xtol_edge", 1e-9, 0.0, 1.0);
    const double ftol_rel = settings.number("ftol_rel", 1e-12, 0.0, 1.0);
    const double ftol_abs = settings.number("ftol_abs", 0.0, 0.0, 1e300);
    const int max_evaluations = settings.integer("max_evaluations", 0, 0, std::numeric_limits<int>::max());
    const int vector_storage = settings.integer("vector_storage", 0, 0, 100000);
    // First step of derivative-free methods and MMA/CCSA, as a fraction of the typical edge.
    const double initial_step = settings.number("initial_step", 0.1, 1e-12, 10.0);
    const std::string barrier = settings.choice("barrier", "value", {"value", "restart"});
    const double barrier_value = settings.number("barrier_value", 1e25, 1e-300, 1e300);
    const int max_restarts = settings.integer("max_restarts", 10, 0, 100000);
    // Box around the start, in typical edges (0: unbounded). Global algorithms need one.
    const double bound = settings.number("bound", global(code) ? 0.5 : 0.0, 0.0, 1e6);
    const bool needs_local = needs_subsidiary(algorithm_);
    const std::string local_code =
        settings.choice("local_algorithm", needs_local ? "LD_LBFGS" : "", [] {
          auto codes = all_algorithm_codes();
          codes.insert("");
          return codes;
        }());
    const int seed = settings.integer("seed", 1, 0, std::numeric_limits<int>::max());
    settings.finish();
    if (global(code) && !(bound > 0.0))
      throw InputError(name_ + ": a global algorithm needs settings.bound > 0 (a box around the start)");
    const std::optional<nlopt::algorithm> local =
        local_code.empty() ? std::nullopt : std::optional(parse_algorithm(local_code, name_ + " settings.local_algorithm"));
    const bool uses_gradient = !derivative_free(code) && !(local && derivative_free(local_code) && needs_local);

    const int n = problem.num_variables();
    if (!uses_gradient && n > kMaxDerivativeFreeVariables)
      throw InputError(name_ + " is derivative-free and does not scale: the problem has " + std::to_string(n) +
                       " variables (" + std::to_string(problem.num_free_nodes()) + " free nodes), at most " +
                       std::to_string(kMaxDerivativeFreeVariables) +
                       " are accepted; use a gradient method (nlopt:LD_LBFGS, paper-cg) or cull to fewer nodes");

    IterationMonitor monitor(problem, options, name_);
    Eigen::VectorXd g(n);
    const double f0 = uses_gradient ? problem.value_and_gradient(x.data(), g.data()) : problem.value(x.data());
    const double* g0 = uses_gradient ? g.data() : nullptr;
    if (n == 0) {
      monitor.record(0, x.data(), f0, g0);
      return monitor.finish(Status::kTargetReached, "no element above p: nothing to move", x.data(), f0);
    }
    if (auto stop = monitor.record(0, x.data(), f0, g0)) return monitor.finish(*stop, "", x.data(), f0);

    nlopt::opt opt(algorithm_, static_cast<unsigned>(n));
    nlopt::srand(static_cast<unsigned long>(seed));
    const double h = problem.typical_edge();
    Evaluator ev(problem, monitor, opt, barrier_value, barrier == "restart");
    ev.best_x = x;
    ev.best_f = f0;
    opt.set_min_objective(Evaluator::trampoline, &ev);
    opt.set_xtol_rel(xtol_rel);
    opt.set_xtol_abs(xtol_edge * h);
    opt.set_ftol_rel(ftol_rel);
    opt.set_ftol_abs(ftol_abs);
    if (vector_storage > 0) opt.set_vector_storage(static_cast<unsigned>(vector_storage));
    opt.set_initial_step(initial_step * h);
    if (bound > 0.0) {
      std::vector<double> lo(n), hi(n);
      for (int i = 0; i < n; ++i) {
        lo[i] = x[i] - bound * h;
        hi[i] = x[i] + bound * h;
      }
      opt.set_lower_bounds(lo);
      opt.set_upper_bounds(hi);
    }
    if (local) {
      nlopt::opt sub(*local, static_cast<unsigned>(n));
      sub.set_xtol_rel(xtol_rel);
      sub.set_xtol_abs(xtol_edge * h);
      sub.set_ftol_rel(ftol_rel);
      sub.set_ftol_abs(ftol_abs);
      sub.set_initial_step(initial_step * h);
      if (vector_storage > 0) sub.set_vector_storage(static_cast<unsigned>(vector_storage));
      opt.set_local_optimizer(sub);
    }
    long evaluation_cap = max_evaluations;
    if (options.max_evaluations > 0)
      evaluation_cap = evaluation_cap > 0 ? std::min(evaluation_cap, options.max_evaluations) : options.max_evaluations;

    std::vector<double> xv(n);
    Status status = Status::kFailed;
    std::string outcome;
    int restarts = 0;
    const long start_evaluations = problem.evaluations();
    for (;;) {
      const double run_start = ev.best_f;
      ev.run_tangled = 0;
      ev.restart_requested = false;
      std::copy(ev.best_x.data(), ev.best_x.data() + n, xv.begin());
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

      std::optional<nlopt::result> result;
      bool roundoff = false, failed = false;
      try {
        double fopt = 0.0;
        result = opt.optimize(xv, fopt);
      } catch (const nlopt::forced_stop&) {
      } catch (const nlopt::roundoff_limited&) {
        roundoff = true;
      } catch (const std::bad_alloc&) {
        throw;
      } catch (const std::exception& e) {
        failed = true;
        outcome = std::string("NLopt failed: ") + e.what();
      }
      if (ev.stop) {
        status = *ev.stop;
        outcome.clear();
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
        outcome = "NLopt stopped at a tangled trial point and made no progress from the best point";
      }
      const bool improved = ev.best_f < run_start;
      const bool worth_restart = improved && (!converged || ev.run_tangled > 0 || ev.restart_requested);
      if (!worth_restart || restarts >= max_restarts) break;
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

}  // namespace

std::unique_ptr<Optimizer> make_nlopt(const std::string& name) {
  const auto colon = name.find(':');
  const std::string algorithm = colon == std::string::npos ? "" : name.substr(colon + 1);
  if (algorithm.empty())
    throw InputError("optimizer '" + name + "': name an NLopt algorithm, e.g. nlopt:LD_LBFGS (also: " + kExamples + ")");
  return std::make_unique<NloptOptimizer>(name, parse_algorithm(algorithm, "optimizer '" + name + "'"));
}

}  // namespace hexshape::optimizers
