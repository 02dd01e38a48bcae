// The minimizer (optimizers/minimizer.hpp) on functions whose minimizers are known by hand:
// every direction with every line search reaches the minimum of a convex quadratic; the
// feasible search never accepts an infeasible point; the Wolfe search's steps meet both
// conditions; a kink ends at a local minimum, a gradient at rounding level at a stationary point;
// callbacks and limits stop it; invalid options are refused with a message.
#include "mesh/generators.hpp"
#include "optimizers/minimizer.hpp"
#include "optimizers/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// F = 1/2 (x - m)'A(x - m) with A = [[4, 1, 0], [1, 3, 1], [0, 1, 2]] (SPD): minimizer m, F = 0 there.
// +infinity outside the ball |x - c| < radius when radius is finite.
class Quadratic : public Objective {
 public:
  Quadratic() {
    A_ << 4, 1, 0, 1, 3, 1, 0, 1, 2;
    m_ << 0.5, -1.0, 1.5;
  }
  int num_variables() const override { return 3; }
  double value(const double* x) override {
    const Eigen::Map<const Eigen::Vector3d> v(x);
    ++values;
    if ((v - center).norm() >= radius) return kInf;
    return 0.5 * (v - m_).dot(A_ * (v - m_)) + offset;
  }
  double value_and_gradient(const double* x, double* g) override {
    const Eigen::Map<const Eigen::Vector3d> v(x);
    Eigen::Map<Eigen::Vector3d> gradient(g);
    gradient = A_ * (v - m_);
    --values;
    ++gradients;
    return value(x);
  }
  Eigen::Vector3d minimizer() const { return m_; }

  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = kInf;
  double offset = 0.0;
  long values = 0, gradients = 0;

 private:
  Eigen::Matrix3d A_;
  Eigen::Vector3d m_;
};

MinimizerOptions configuration(DirectionType direction, LineSearchType search) {
  MinimizerOptions o;
  o.direction.type = direction;
  o.line_search.type = search;
  o.initial_step_length = 0.5;
  o.max_iterations = 2000;
  return o;
}

// Stops once max |g| is below a tolerance; records every iterate.
class Recorder : public MinimizerCallback {
 public:
  explicit Recorder(double tolerance) : tolerance_(tolerance) {}
  std::optional<Status> operator()(const IterationState& s) override {
    iterates.push_back(s.x);
    values.push_back(s.value);
    if (s.gradient.cwiseAbs().maxCoeff() <= tolerance_) return Status::kConverged;
    return std::nullopt;
  }
  std::vector<Eigen::VectorXd> iterates;
  std::vector<double> values;

 private:
  double tolerance_;
};

TEST(Minimizer, EveryDirectionAndLineSearchFindsTheMinimumOfAQuadratic) {
  for (DirectionType direction : {DirectionType::kSteepestDescent, DirectionType::kPolakRibiere, DirectionType::kLbfgs,
                                  DirectionType::kDenseBfgs})
    for (LineSearchType search : {LineSearchType::kFeasibleArmijo, LineSearchType::kStrongWolfe}) {
      SCOPED_TRACE(to_string(direction) + " + " + to_string(search));
      Quadratic f;
      Eigen::VectorXd x = Eigen::Vector3d(2.0, -1.0, 0.5);
      Recorder recorder(1e-10);
      MinimizerSummary summary;
      Solve(configuration(direction, search), f, x, &recorder, &summary);
      EXPECT_EQ(summary.status, Status::kConverged) << summary.FullReport();
      EXPECT_TRUE(summary.stopped_by_callback);
      EXPECT_LT((x - f.minimizer()).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_EQ(summary.evaluations, f.values);
      EXPECT_EQ(summary.gradient_evaluations, f.gradients);
      EXPECT_EQ(summary.iterations + 1, static_cast<int>(recorder.values.size()));
      // Every accepted step lowers F.
      for (std::size_t i = 1; i < recorder.values.size(); ++i) EXPECT_LT(recorder.values[i], recorder.values[i - 1]);
    }
}

TEST(Minimizer, QuasiNewtonNeedsFewIterationsOnAQuadratic) {
  // BFGS with exact curvature pairs on a 3-variable quadratic: a handful of steps, far fewer
  // than steepest descent needs.
  Quadratic a, b;
  Eigen::VectorXd xa = Eigen::Vector3d(2.0, -1.0, 0.5), xb = xa;
  Recorder ra(1e-10), rb(1e-10);
  MinimizerSummary sa, sb;
  Solve(configuration(DirectionType::kLbfgs, LineSearchType::kStrongWolfe), a, xa, &ra, &sa);
  Solve(configuration(DirectionType::kSteepestDescent, LineSearchType::kStrongWolfe), b, xb, &rb, &sb);
  EXPECT_LE(sa.iterations, 12);
  EXPECT_GT(sb.iterations, 2 * sa.iterations);
}

TEST(Minimizer, FeasibleSearchNeverAcceptsAnInfeasiblePoint) {
  // The minimizer of the quadratic lies outside the ball: the iterates must stay inside and end
  // near its boundary.
  for (DirectionType direction : {DirectionType::kPolakRibiere, DirectionType::kLbfgs, DirectionType::kDenseBfgs}) {
    SCOPED_TRACE(to_string(direction));
    Quadratic f;
    f.radius = 0.5 * f.minimizer().norm();
    Eigen::VectorXd x = Eigen::Vector3d::Zero();
    Recorder recorder(1e-12);
    MinimizerOptions o = configuration(direction, LineSearchType::kFeasibleArmijo);
    o.line_search.gradient_at_trials = direction != DirectionType::kPolakRibiere;
    o.max_iterations = 300;
    MinimizerSummary summary;
    Solve(o, f, x, &recorder, &summary);
    for (const auto& xi : recorder.iterates) EXPECT_LT(xi.norm(), f.radius);
    EXPECT_GT(x.norm(), 0.9 * f.radius);
    EXPECT_NE(summary.status, Status::kFailed);
  }
}

TEST(Minimizer, InfeasibleStartIsRefused) {
  Quadratic f;
  f.radius = 1.0;
  Eigen::VectorXd x = Eigen::Vector3d(2.0, 0.0, 0.0);
  MinimizerSummary summary;
  Solve(configuration(DirectionType::kPolakRibiere, LineSearchType::kFeasibleArmijo), f, x, nullptr, &summary);
  EXPECT_EQ(summary.status, Status::kFailed);
  EXPECT_NE(summary.message.find("infeasible"), std::string::npos);
}

TEST(LineSearch, StrongWolfeStepMeetsBothConditions) {
  // Along d = -g from x0 = (2, -1, 0.5) on the quadratic: F(a) is a parabola, so the conditions
  // can be checked against the exact F and slope at the returned step.
  Quadratic f;
  const Eigen::VectorXd x = Eigen::Vector3d(2.0, -1.0, 0.5);
  Eigen::VectorXd g(3);
  const double f0 = f.value_and_gradient(x.data(), g.data());
  const Eigen::VectorXd d = -g;
  LineSearchOptions o;
  o.type = LineSearchType::kStrongWolfe;
  const auto search = make_line_search(o);
  LineSearchWorkspace work;
  search->reserve(work, 3);
  for (double a0 : {1e-4, 0.01, 1.0, 100.0}) {
    const LineSearchResult r = search->search(f, x, f0, g, d, a0, work, {});
    ASSERT_GT(r.alpha, 0.0) << a0;
    EXPECT_TRUE(r.curvature_met) << a0;
    Eigen::VectorXd gt(3);
    const Eigen::VectorXd xt = x + r.alpha * d;
    const double ft = f.value_and_gradient(xt.data(), gt.data());
    EXPECT_DOUBLE_EQ(ft, r.value);
    EXPECT_LE(ft, f0 + o.armijo * r.alpha * g.dot(d)) << a0;
    EXPECT_LE(std::abs(gt.dot(d)), o.curvature * std::abs(g.dot(d))) << a0;
    EXPECT_TRUE(work.trial.isApprox(xt));
    EXPECT_TRUE(work.trial_gradient.isApprox(gt));
  }
}

TEST(LineSearch, FeasibleArmijoInterpolatesAndExtrapolates) {
  // On F(a) = (a - 1)^2 along d = 1 from 0 (slope -2): a first trial of 4 is rejected
  // (F = 9 > 1 - 8 c1) and the quadratic through F(0), F'(0), F(4) is F itself, so its
  // minimizer 1 is the next trial, kept in [0.4, 2]: accepted, with F = 0.
  class Parabola : public Objective {
   public:
    int num_variables() const override { return 1; }
    double value(const double* x) override { return (x[0] - 1.0) * (x[0] - 1.0); }
    double value_and_gradient(const double* x, double* g) override {
      g[0] = 2.0 * (x[0] - 1.0);
      return value(x);
    }
  } f;
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(1), g = Eigen::VectorXd::Constant(1, -2.0),
                        d = Eigen::VectorXd::Constant(1, 1.0);
  LineSearchOptions o;
  const auto search = make_line_search(o);
  LineSearchWorkspace work;
  search->reserve(work, 1);
  LineSearchResult r = search->search(f, x, 1.0, g, d, 4.0, work, {});
  EXPECT_DOUBLE_EQ(r.alpha, 1.0);
  EXPECT_DOUBLE_EQ(r.value, 0.0);
  EXPECT_EQ(r.trials, 2);
  // A first trial of 0.125 is accepted and doubled while F decreases: 0.25, 0.5, 1, then 2 is
  // no better than 1 (F(2) = F(0)), so the step is 1 after 5 evaluations.
  r = search->search(f, x, 1.0, g, d, 0.125, work, {});
  EXPECT_DOUBLE_EQ(r.alpha, 1.0);
  EXPECT_EQ(r.trials, 5);
  EXPECT_DOUBLE_EQ(work.trial[0], 1.0);
  // Without interpolation the step halves: 4, 2, then 1 (F(2) = 1 fails Armijo).
  o.interpolate = false;
  o.max_extrapolations = 0;
  r = make_line_search(o)->search(f, x, 1.0, g, d, 4.0, work, {});
  EXPECT_DOUBLE_EQ(r.alpha, 1.0);
  EXPECT_EQ(r.trials, 3);
}

// F = |x_0| + x_1^2: a kink at x_0 = 0 where no descent step exists along either direction.
class Kink : public Objective {
 public:
  int num_variables() const override { return 2; }
  double value(const double* x) override { return std::abs(x[0]) + x[1] * x[1]; }
  double value_and_gradient(const double* x, double* g) override {
    g[0] = x[0] >= 0.0 ? 1.0 : -1.0;
    g[1] = 2.0 * x[1];
    return value(x);
  }
};

// F = x^2 with a gradient that carries a rounding-sized error at the minimum.
class RoundedBowl : public Objective {
 public:
  int num_variables() const override { return 1; }
  double value(const double* x) override { return x[0] * x[0]; }
  double value_and_gradient(const double* x, double* g) override {
    g[0] = 2.0 * x[0] + 1e-20;
    return value(x);
  }
};

TEST(Minimizer, KinkIsALocalMinimumAndRoundingLevelGradientAStationaryPoint) {
  Kink kink;
  Eigen::VectorXd x = Eigen::Vector2d(0.0, 0.0);
  MinimizerOptions o = configuration(DirectionType::kPolakRibiere, LineSearchType::kFeasibleArmijo);
  o.stationary_decrease = 1e-13;
  MinimizerSummary summary;
  Solve(o, kink, x, nullptr, &summary);
  EXPECT_EQ(summary.status, Status::kLocalMinimum) << summary.FullReport();
  EXPECT_EQ(summary.iterations, 0);
  EXPECT_EQ(summary.restarts, 1);

  RoundedBowl bowl;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
  Solve(o, bowl, y, nullptr, &summary);
  EXPECT_EQ(summary.status, Status::kConverged) << summary.FullReport();
  EXPECT_NE(summary.message.find("stationary point"), std::string::npos);
  o.stationary_decrease = 0.0;
  Solve(o, bowl, y, nullptr, &summary);
  EXPECT_EQ(summary.status, Status::kLocalMinimum);
}

TEST(Minimizer, ZeroGradientConvergesAtOnce) {
  class Flat : public Objective {
   public:
    int num_variables() const override { return 2; }
    double value(const double*) override { return 1.0; }
    double value_and_gradient(const double*, double* g) override {
      g[0] = g[1] = 0.0;
      return 1.0;
    }
  } flat;
  Eigen::VectorXd x = Eigen::Vector2d(1.0, 2.0);
  MinimizerSummary summary;
  Solve(configuration(DirectionType::kLbfgs, LineSearchType::kStrongWolfe), flat, x, nullptr, &summary);
  EXPECT_EQ(summary.status, Status::kConverged);
  EXPECT_EQ(summary.iterations, 0);
}

TEST(Minimizer, StopsByLowerBoundDecreaseIterationsCallbackAndLimits) {
  MinimizerOptions o = configuration(DirectionType::kLbfgs, LineSearchType::kStrongWolfe);
  MinimizerSummary summary;
  {
    Quadratic f;
    Eigen::VectorXd x = Eigen::Vector3d(2.0, -1.0, 0.5);
    o.max_iterations = 2;
    Solve(o, f, x, nullptr, &summary);
    EXPECT_EQ(summary.status, Status::kIterationLimit);
    EXPECT_EQ(summary.iterations, 2);
  }
  {
    Quadratic f;
    Eigen::VectorXd x = Eigen::Vector3d(2.0, -1.0, 0.5);
    o.max_iterations = 1000;
    o.value_lower_bound = 0.01;
    Solve(o, f, x, nullptr, &summary);
    EXPECT_EQ(summary.status, Status::kConverged);
    EXPECT_LE(summary.final_value, 0.01);
    EXPECT_GT(summary.final_value, 0.0);
    EXPECT_NE(summary.message.find("lower bound"), std::string::npos);
    o.value_lower_bound = -kInf;
  }
  {
    Quadratic f;
    Eigen::VectorXd x = Eigen::Vector3d(2.0, -1.0, 0.5);
    f.offset = 1.0;  // F -> 1: a relative decrease test that can hold
    o.relative_decrease = 1e-3;
    Solve(o, f, x, nullptr, &summary);
    EXPECT_LT(summary.final_value, 1.01);
    EXPECT_EQ(summary.status, Status::kConverged);
    EXPECT_NE(summary.message.find("stopped decreasing"), std::string::npos);
    o.relative_decrease = 0.0;
  }
  {
    class StopAtThree : public MinimizerCallback {
     public:
      std::optional<Status> operator()(const IterationState& s) override {
        return s.iteration == 3 ? std::optional<Status>(Status::kTimeLimit) : std::nullopt;
      }
    } stop;
    Quadratic f;
    Eigen::VectorXd x = Eigen::Vector3d(2.0, -1.0, 0.5);
    Solve(configuration(DirectionType::kSteepestDescent, LineSearchType::kFeasibleArmijo), f, x, &stop, &summary);
    EXPECT_EQ(summary.status, Status::kTimeLimit);
    EXPECT_TRUE(summary.stopped_by_callback);
    EXPECT_EQ(summary.iterations, 3);
  }
  {
    // A limit between line-search trials: the first trial (a huge step) is rejected, and the
    // limit test then ends the run with x unchanged.
    class Limit : public MinimizerCallback {
     public:
      std::optional<Status> operator()(const IterationState&) override { return std::nullopt; }
      std::optional<Status> check_limits() override { return Status::kInterrupted; }
    } limit;
    Quadratic f;
    const Eigen::VectorXd x0 = Eigen::Vector3d(2.0, -1.0, 0.5);
    Eigen::VectorXd x = x0;
    MinimizerOptions p = configuration(DirectionType::kPolakRibiere, LineSearchType::kFeasibleArmijo);
    p.initial_step_length = 1e6;
    p.check_limits_in_line_search = true;
    Solve(p, f, x, &limit, &summary);
    EXPECT_EQ(summary.status, Status::kInterrupted);
    EXPECT_EQ(summary.iterations, 0);
    EXPECT_EQ(x, x0);
  }
}

TEST(Minimizer, InvalidOptionsAreRefusedWithAMessage) {
  std::string error;
  MinimizerOptions o;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.line_search.armijo = 0.7;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("armijo"), std::string::npos);
  o = {};
  o.direction.type = DirectionType::kLbfgs;
  o.direction.memory = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("memory"), std::string::npos);
  o = {};
  o.line_search.type = LineSearchType::kStrongWolfe;
  o.line_search.curvature = 1e-5;
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.initial_step_length = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(Minimizer, ReportsNameTheConfigurationAndTheOutcome) {
  Quadratic f;
  Eigen::VectorXd x = Eigen::Vector3d(2.0, -1.0, 0.5);
  MinimizerSummary summary;
  MinimizerOptions o = configuration(DirectionType::kDenseBfgs, LineSearchType::kFeasibleArmijo);
  o.max_iterations = 4;
  Solve(o, f, x, nullptr, &summary);
  const std::string brief = summary.BriefReport(), full = summary.FullReport();
  EXPECT_NE(brief.find("dense-bfgs + feasible-armijo"), std::string::npos) << brief;
  EXPECT_NE(brief.find("iteration-limit after 4 iterations"), std::string::npos) << brief;
  EXPECT_EQ(brief.find('\n'), std::string::npos);
  EXPECT_NE(full.find("iteration limit reached"), std::string::npos) << full;
}

}  // namespace
}  // namespace hexshape::optimizers

namespace hexshape::optimizers {
namespace {

// A perturbed grid whose optimum is the uniform grid: paper-cg and lbfgs run to their end
// (no target) with floor 0 and no culling stop there as converged (a stationary point), not
// at a "local minimum", with every corner back at kappa/3 = 1.
TEST(MinimizerOnProblem, ExactOptimumIsAStationaryPointNotALocalMinimum) {
  for (const std::string name : {"paper-cg", "lbfgs"}) {
    mesh::HexMesh m = mesh::structured_box(5, 5, 5);
    mesh::PerturbOptions perturb;
    perturb.amplitude = 0.2;
    perturb.seed = 3;
    mesh::perturb_free_nodes(m, perturb);
    ProblemOptions po;
    po.floor = 0.0;
    po.cull = false;
    const auto problem = make_problem(m, "condition", po);
    OptimizerOptions oo;
    oo.stop_at_target = false;
    Eigen::VectorXd x = problem->initial_point();
    const Summary s = make_optimizer(name)->minimize(*problem, x, oo);
    SCOPED_TRACE(name);
    EXPECT_EQ(s.status, Status::kConverged) << s.reason;
    EXPECT_NE(s.reason.find("stationary point"), std::string::npos) << s.reason;
    EXPECT_LT(s.final.max_condition, 1.0 + 1e-6);
  }
}

}  // namespace
}  // namespace hexshape::optimizers
