#pragma once
// What a minimizer sees of a problem (minimizer.hpp): a function of n variables, its value and
// gradient, +infinity where the point is infeasible (a tangled element for the shape objectives;
// the untangling objectives are finite everywhere). The shape Problem, the untangling objectives
// and the node patches of the experiments all implement it; nothing else about them reaches the
// minimizer. Evaluation may count calls or reuse scratch space, hence non-const.
namespace hexshape::optimizers {

class Objective {
 public:
  virtual ~Objective() = default;
  virtual int num_variables() const = 0;
  // F(x), +infinity when x is infeasible. x has num_variables() entries.
  virtual double value(const double* x) = 0;
  // F(x) and dF/dx into g (num_variables() entries; unspecified when F is +infinity).
  virtual double value_and_gradient(const double* x, double* g) = 0;
};

}  // namespace hexshape::optimizers
