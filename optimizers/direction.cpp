#include "optimizers/direction.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <stdexcept>
#include <cmath>
#include <vector>

namespace hexshape::optimizers {
namespace {

// The step rule of Nocedal and Wright (3.60) for directions without a natural scale:
// alpha0 = alpha_prev (g_prev.d_prev) / (g.d), at most 10 scaled steps; `scaled` at the start.
double scaled_history_step(double slope, double scaled, const StepHistory& h) {
  double alpha0 = h.previous_alpha > 0.0 ? h.previous_alpha * h.previous_slope / slope : 0.0;
  if (!(alpha0 > 0.0) || !std::isfinite(alpha0)) alpha0 = scaled;
  return std::min(alpha0, 10.0 * scaled);
}

class SteepestDescent final : public Direction {
 public:
  void compute(const Eigen::VectorXd& g, const Eigen::VectorXd&, Eigen::VectorXd& d) override { d = -g; }
  bool retry_along_steepest_descent() const override { return false; }
  void reset() override {}
  void update(const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&,
              bool) override {}
  double initial_step(double slope, double scaled, const StepHistory& h) const override {
    return scaled_history_step(slope, scaled, h);
  }
};

class PolakRibiere final : public Direction {
 public:
  explicit PolakRibiere(const Reduction& reduce) : reduce_(reduce) {}
  void compute(const Eigen::VectorXd& g, const Eigen::VectorXd& g_prev, Eigen::VectorXd& d) override {
    if (fresh_) {
      d = -g;
    } else {
      change_ = g - g_prev;
      const Eigen::VectorXd* a[2] = {&g, &g_prev};
      const Eigen::VectorXd* b[2] = {&change_, &g_prev};
      double terms[2];
      reduce_.dots(2, a, b, terms);
      const double beta = terms[0] / terms[1];
      d = -g + (std::isfinite(beta) ? beta : 0.0) * d;
      if (!(reduce_.dot(g, d) < 0.0)) d = -g;
    }
    fresh_ = false;
  }
  // The paper's procedure retries along -g whatever the failed direction was.
  bool retry_along_steepest_descent() const override { return true; }
  void reset() override { fresh_ = true; }
  void update(const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&,
              bool) override {}
  double initial_step(double slope, double scaled, const StepHistory& h) const override {
    return scaled_history_step(slope, scaled, h);
  }

 private:
  const Reduction& reduce_;
  Eigen::VectorXd change_;  // g - g_prev
  bool fresh_ = true;
};

class Lbfgs final : public Direction {
 public:
  Lbfgs(const DirectionOptions& options, int n, const Reduction& reduce)
      : reduce_(reduce),
        memory_(options.memory),
        ratio_(options.curvature_ratio),
        s_(memory_, Eigen::VectorXd(n)),
        y_(memory_, Eigen::VectorXd(n)),
        rho_(memory_),
        alpha_(memory_),
        s_new_(n),
        y_new_(n) {}

  void compute(const Eigen::VectorXd& g, const Eigen::VectorXd&, Eigen::VectorXd& d) override {
    d = -g;
    steepest_ = pairs_ == 0;
    if (steepest_) return;
    // Two-loop recursion, newest pair first.
    for (int i = 0; i < pairs_; ++i) {
      const int slot = (newest_ - i + memory_) % memory_;
      alpha_[slot] = rho_[slot] * reduce_.dot(s_[slot], d);
      d -= alpha_[slot] * y_[slot];
    }
    d *= gamma_;
    for (int i = pairs_ - 1; i >= 0; --i) {
      const int slot = (newest_ - i + memory_) % memory_;
      const double beta = rho_[slot] * reduce_.dot(y_[slot], d);
      d += (alpha_[slot] - beta) * s_[slot];
    }
    if (!(reduce_.dot(g, d) < 0.0)) {
      // Rounding has spoilt the estimate: start it afresh.
      reset();
      steepest_ = true;
      d = -g;
    }
  }
  bool retry_along_steepest_descent() const override { return !steepest_; }
  void reset() override { pairs_ = 0; }
  void update(const Eigen::VectorXd& x_prev, const Eigen::VectorXd& x, const Eigen::VectorXd& g_prev,
              const Eigen::VectorXd& g, bool curvature_met) override {
    if (!curvature_met) return;
    s_new_ = x - x_prev;
    y_new_ = g - g_prev;
    // s.y, |s|^2, |y|^2 in one reduction.
    const Eigen::VectorXd* a[3] = {&s_new_, &s_new_, &y_new_};
    const Eigen::VectorXd* b[3] = {&y_new_, &s_new_, &y_new_};
    double products[3];
    reduce_.dots(3, a, b, products);
    const double sy = products[0];
    if (!(sy > 1e-300) || (ratio_ > 0.0 && !(sy > ratio_ * std::sqrt(products[1]) * std::sqrt(products[2])))) return;
    newest_ = (newest_ + 1) % memory_;
    s_[newest_].swap(s_new_);
    y_[newest_].swap(y_new_);
    rho_[newest_] = 1.0 / sy;
    gamma_ = sy / products[2];
    pairs_ = std::min(pairs_ + 1, memory_);
  }
  double initial_step(double, double scaled, const StepHistory&) const override { return steepest_ ? scaled : 1.0; }

 private:
  const Reduction& reduce_;
  int memory_;
  double ratio_;
  std::vector<Eigen::VectorXd> s_, y_;  // ring of pairs; newest_ is the last one stored
  std::vector<double> rho_, alpha_;
  Eigen::VectorXd s_new_, y_new_;
  int pairs_ = 0, newest_ = -1;
  double gamma_ = 1.0;
  bool steepest_ = true;
};

// Small dense algebra in plain loops: the dimensions here are a few, and GCC 12 warns
// spuriously about Eigen's AVX-512 reductions on dynamic vectors.
double dot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}
// y = -H g
void minus_product(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, Eigen::VectorXd& y) {
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < g.size(); ++j) s += H(i, j) * g[j];
    y[i] = -s;
  }
}

class DenseBfgs final : public Direction {
 public:
  DenseBfgs(const DirectionOptions& options, int n)
      : max_step_(options.max_step), H_(Eigen::MatrixXd::Identity(n, n)), s_(n), y_(n), Hy_(n) {}

  void compute(const Eigen::VectorXd& g, const Eigen::VectorXd&, Eigen::VectorXd& d) override {
    minus_product(H_, g, d);
    if (!(dot(g, d) < 0.0)) {
      reset();
      d = -g;
    }
    const double length = std::sqrt(dot(d, d));
    if (fresh_ || length > max_step_) d *= std::min(1.0, max_step_ / length);
  }
  bool retry_along_steepest_descent() const override { return !fresh_; }
  void reset() override {
    H_.setIdentity();
    fresh_ = true;
  }
  void update(const Eigen::VectorXd& x_prev, const Eigen::VectorXd& x, const Eigen::VectorXd& g_prev,
              const Eigen::VectorXd& g, bool curvature_met) override {
    if (!curvature_met) return;
    const Eigen::Index n = x.size();
    for (Eigen::Index i = 0; i < n; ++i) {
      s_[i] = x[i] - x_prev[i];
      y_[i] = g[i] - g_prev[i];
    }
    const double sy = dot(s_, y_);
    if (!(sy > 1e-300)) return;
    // H <- (I - rho s y^t) H (I - rho y s^t) + rho s s^t.
    if (fresh_) H_ *= sy / dot(y_, y_);
    minus_product(H_, y_, Hy_);
    Hy_ = -Hy_;
    const double rho = 1.0 / sy, c = rho * rho * dot(y_, Hy_) + rho;
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) H_(i, j) += c * s_[i] * s_[j] - rho * (Hy_[i] * s_[j] + s_[i] * Hy_[j]);
    fresh_ = false;
  }
  double initial_step(double, double, const StepHistory&) const override { return 1.0; }

 private:
  double max_step_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd s_, y_, Hy_;
  bool fresh_ = true;
};

}  // namespace

std::string to_string(DirectionType t) {
  switch (t) {
    case DirectionType::kSteepestDescent: return "steepest-descent";
    case DirectionType::kPolakRibiere: return "polak-ribiere";
    case DirectionType::kLbfgs: return "lbfgs";
    case DirectionType::kDenseBfgs: return "dense-bfgs";
  }
  return "unknown";
}

bool DirectionOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "direction: " + why;
    return false;
  };
  if (type == DirectionType::kLbfgs && memory < 1) return fail("memory must be >= 1");
  if (!(curvature_ratio >= 0.0 && curvature_ratio < 1.0)) return fail("curvature_ratio must be in [0, 1)");
  if (!(max_step > 0.0)) return fail("max_step must be > 0");
  return true;
}

std::unique_ptr<Direction> make_direction(const DirectionOptions& options, int n, const Reduction& reduce) {
  switch (options.type) {
    case DirectionType::kSteepestDescent: return std::make_unique<SteepestDescent>();
    case DirectionType::kPolakRibiere: return std::make_unique<PolakRibiere>(reduce);
    case DirectionType::kLbfgs: return std::make_unique<Lbfgs>(options, n, reduce);
    case DirectionType::kDenseBfgs:
      // A dense inverse Hessian needs every variable on one process.
      if (reduce.distributed()) throw std::invalid_argument("dense-bfgs: not for a distributed objective");
      return std::make_unique<DenseBfgs>(options, n);
  }
  return std::make_unique<PolakRibiere>(reduce);
}

}  // namespace hexshape::optimizers
