// smart-laplace: Laplacian smoothing that only accepts moves that do no harm. Each free node in
// turn (Gauss-Seidel, increasing id) is tried at the centroid of its edge neighbours, and the
// move is kept only when no element around the node tangles and the worst element condition
// around the node (NodeNeighbourhood::worst_condition_around: worst corner kappa/n or RMS, the
// problem's measure) does not get worse; otherwise the node stays. One sweep is one iteration; it has
// converged when the largest accepted move in a sweep is below `tolerance` times the typical edge
// (in particular when no move is accepted).
//
// Every accepted state is untangled, so the result never is; a node's local worst condition
// never increases when it moves, although a neighbour's later move can still raise it.
//
// Trace: one row every `record_every` sweeps (and at the last one).
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/node_neighbourhood.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

#include <algorithm>

namespace hexshape::optimizers {
namespace {

class SmartLaplace final : public Optimizer {
 public:
  std::string name() const override { return "smart-laplace"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const SmartLaplaceSettings settings = SmartLaplaceSettings::parse(options.settings);
    const double tolerance = settings.tolerance;
    const int record_every = settings.record_every;

    IterationMonitor monitor(problem, options, name());
    const int nf = problem.num_free_nodes();
    double f = problem.value(x.data());
    if (auto end = monitor.start(x.data(), f, nullptr)) return *end;

    const double move_tolerance = tolerance * problem.typical_edge();
    const NodeNeighbourhood& nodes = problem.neighbourhood();
    long accepted_total = 0, rejected_total = 0;
    auto counts = [&] {
      return "; " + std::to_string(accepted_total) + " moves accepted, " + std::to_string(rejected_total) + " rejected";
    };
    for (int sweep = 1;; ++sweep) {
      double largest = 0.0;
      for (int i = 0; i < nf; ++i) {
        const Eigen::Vector3d centroid = nodes.neighbour_centroid(i, x.data());
        Eigen::Map<Eigen::Vector3d> xi(x.data() + 3 * i);
        const Eigen::Vector3d old = xi;
        const double move = (centroid - old).norm();
        if (move == 0.0) continue;
        const double before = nodes.worst_condition_around(i, x.data());
        xi = centroid;
        const double after = nodes.worst_condition_around(i, x.data());
        if (after <= before) {  // false when `after` is +infinity (tangled)
          largest = std::max(largest, move);
          ++accepted_total;
        } else {
          xi = old;
          ++rejected_total;
        }
      }
      const bool converged = largest < move_tolerance;
      if (sweep % record_every == 0 || converged || sweep >= options.max_iterations) {
        f = problem.value(x.data());
        if (auto stop = monitor.record(sweep, x.data(), f, nullptr))
          return monitor.finish(*stop, IterationMonitor::describe(*stop) + counts(), x.data(), f);
      } else if (auto stop = monitor.check_limits()) {
        f = problem.value(x.data());
        return monitor.finish(*stop, IterationMonitor::describe(*stop) + counts(), x.data(), f);
      }
      if (converged)
        return monitor.finish(Status::kConverged,
                              "converged: largest accepted move below " + std::to_string(tolerance) +
                                  " of the typical edge" + counts(),
                              x.data(), f);
    }
  }
};

}  // namespace

std::unique_ptr<Optimizer> make_smart_laplace(const std::string&) { return std::make_unique<SmartLaplace>(); }

}  // namespace hexshape::optimizers
