// The untangling methods under optimizer names, so that they are listed and chosen like any
// optimizer: "untangle" (auto), "untangle-knupp", "untangle-regularized". optimize() recognizes
// these names and runs only the untangling stage on the mesh. Given a shape Problem (which
// refuses tangled elements, so its mesh is already untangled) there is nothing to do.
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/untangle.hpp"

namespace hexshape::optimizers {
namespace {

class UntangleOptimizer final : public Optimizer {
 public:
  explicit UntangleOptimizer(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    IterationMonitor monitor(problem, options, name_);
    const double f = problem.value(x.data());
    monitor.record(0, x.data(), f, nullptr);
    return monitor.finish(Status::kConverged, "the mesh is untangled: nothing to untangle", x.data(), f);
  }

 private:
  std::string name_;
};

}  // namespace

bool is_untangle_optimizer(const std::string& name) {
  return name == "untangle" || name == "untangle-knupp" || name == "untangle-regularized";
}

UntangleMethod untangle_method_of(const std::string& name) {
  if (name == "untangle-knupp") return UntangleMethod::kKnupp;
  if (name == "untangle-regularized") return UntangleMethod::kRegularized;
  return UntangleMethod::kAuto;
}

std::unique_ptr<Optimizer> make_untangle(const std::string& name) { return std::make_unique<UntangleOptimizer>(name); }

}  // namespace hexshape::optimizers
