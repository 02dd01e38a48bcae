#pragma once
// What a minimizer sees of a problem (minimizer.hpp): a function of n variables, its value and
// gradient, +infinity where the point is infeasible (a tangled element for the shape objectives;
// the untangling objectives are finite everywhere). The shape Problem, the untangling objectives
// and the node patches of the experiments all implement it; nothing else about them reaches the
// minimizer. Evaluation may count calls or reuse scratch space, hence non-const.
//
// A distributed objective (a Problem over one piece of a partitioned mesh) holds on each process
// only the variables that process owns, and its value is already the global F (+infinity on one
// process is +infinity on all). The minimizer then needs its vector reductions (dot products, the
// largest entry) taken over all processes, so that every process takes the same decisions and the
// same step: it asks the objective's Reduction, which on one process is the identity.
#include "optimizers/exact_sum.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <new>

namespace hexshape::optimizers {

class Reduction {
 public:
  virtual ~Reduction() = default;
  // In place: the element-wise sum / max over all processes of `count` values.
  virtual void sum(double* values, int count) const { (void)values, (void)count; }
  virtual void max(double* values, int count) const { (void)values, (void)count; }
  // In place: the element-wise sum over all processes of `count` integers (ExactSum's words).
  virtual void sum_words(std::int64_t* words, int count) const { (void)words, (void)count; }
  virtual bool distributed() const { return false; }

  // The exact totals over all processes of `count` accumulators, each rounded once into out[i]:
  // the same bits for any split of the terms among the processes and threads (one reduction).
  // At most kMaxExact accumulators at once (no allocation: the node patches call this per step).
  static constexpr int kMaxExact = 8;
  void sum_exact(ExactSum* sums, int count, double* out) const {
    std::int64_t words[kMaxExact * ExactSum::kWords];
    for (int i = 0; i < count; ++i) sums[i].words(words + i * ExactSum::kWords);
    sum_words(words, count * ExactSum::kWords);
    for (int i = 0; i < count; ++i) out[i] = ExactSum::value_of(words + i * ExactSum::kWords);
  }
  // Dot products a_i . b_i over all processes, exact before one rounding (sum_exact).
  void dots(int count, const Eigen::VectorXd* const* a, const Eigen::VectorXd* const* b, double* out) const {
    alignas(ExactSum) unsigned char storage[kMaxExact * sizeof(ExactSum)];
    ExactSum* sums = reinterpret_cast<ExactSum*>(storage);  // only `count` of them made (zeroed)
    for (int i = 0; i < count; ++i) new (sums + i) ExactSum();
    for (int i = 0; i < count; ++i) sums[i].add_products(a[i]->data(), b[i]->data(), a[i]->size());
    sum_exact(sums, count, out);
  }
  double dot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    const Eigen::VectorXd* pa = &a;
    const Eigen::VectorXd* pb = &b;
    double s;
    dots(1, &pa, &pb, &s);
    return s;
  }
  // max |v_i| over all processes (0 for no entries anywhere).
  double max_abs(const Eigen::VectorXd& v) const {
    double m = v.size() > 0 ? v.cwiseAbs().maxCoeff() : 0.0;
    max(&m, 1);
    return m;
  }
  double max_of(double v) const {
    max(&v, 1);
    return v;
  }

  // The identity: one process.
  static const Reduction& local() {
    static const Reduction r;
    return r;
  }
};

class Objective {
 public:
  virtual ~Objective() = default;
  virtual int num_variables() const = 0;
  // F(x), +infinity when x is infeasible. x has num_variables() entries.
  virtual double value(const double* x) = 0;
  // F(x) and dF/dx into g (num_variables() entries; unspecified when F is +infinity).
  virtual double value_and_gradient(const double* x, double* g) = 0;
  // Reductions over the processes sharing the variables (the identity on one process).
  virtual const Reduction& reduction() const { return Reduction::local(); }
};

}  // namespace hexshape::optimizers
