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

// A shape Problem seen as an Objective.
class ProblemObjective final : public Objective {
 public:
  explicit ProblemObjective(Problem& problem) : problem_(problem) {}
  int num_variables() const override { return problem_.num_variables(); }
  double value(const double* x) override { return problem_.value(x); }
  double value_and_gradient(const double* x, double* g) override { return problem_.value_and_gradient(x, g); }
  const Reduction& reduction() const override { return problem_.reduction(); }

 private:
  Problem& problem_;
};

// A decrease of F below this fraction of 1 + |F| is rounding (MinimizerOptions::stationary_decrease):
// a few hundred units in the last place of F.
inline constexpr double kRoundingDecrease = 1e-13;

// x starts at the problem's initial point and ends at the last accepted iterate.
Summary minimize_problem(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options,
                         const MinimizerOptions& minimizer, const std::string& optimizer);

}  // namespace hexshape::optimizers
