#pragma once
// The minimizer (minimizer.hpp) on a shape Problem: the IterationMonitor is its callback (the
// trace row at every iterate, progress, the target p, tolerances and limits) and the monitor's
// Summary is the optimizer's. paper-cg and lbfgs are two configurations of this call.
#include "optimizers/minimizer.hpp"
#include "optimizers/objective.hpp"
#include "optimizers/optimizer.hpp"

#include <Eigen/Core>

#include <string>

namespace hexshape::optimizers {

// A shape Problem seen as an Objective: the paper's F, or with `power` its L^q variant
// (Problem::value with a power; worst-cg's stages). The problem is not changed.
class ProblemObjective final : public Objective {
 public:
  explicit ProblemObjective(Problem& problem, metrics::Power power = {}) : problem_(problem), power_(power) {}
  int num_variables() const override { return problem_.num_variables(); }
  double value(const double* x) override { return problem_.value(x, power_); }
  double value_and_gradient(const double* x, double* g) override { return problem_.value_and_gradient(x, g, power_); }
  const Reduction& reduction() const override { return problem_.reduction(); }

 private:
  Problem& problem_;
  metrics::Power power_;
};

// A decrease of F below this fraction of 1 + |F| is rounding (MinimizerOptions::stationary_decrease):
// a few hundred units in the last place of F.
inline constexpr double kRoundingDecrease = 1e-13;

// x starts at the problem's initial point and ends at the last accepted iterate.
Summary minimize_problem(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options,
                         const MinimizerOptions& minimizer, const std::string& optimizer);
// The same minimizing `objective`, a function of the problem's variables (a ProblemObjective
// with a power); the monitor still reports the problem's quality.
Summary minimize_problem(Problem& problem, Objective& objective, Eigen::VectorXd& x, const OptimizerOptions& options,
                         const MinimizerOptions& minimizer, const std::string& optimizer);

struct PaperCgSettings;
// paper-cg's configuration of the minimizer (paper_cg.cpp), for the optimizers built on it.
MinimizerOptions paper_cg_minimizer(const PaperCgSettings& settings, const Problem& problem);

}  // namespace hexshape::optimizers
