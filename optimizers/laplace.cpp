// laplace: plain Laplacian smoothing, the smoother the paper compares against (Section 5: "with
// a tight tolerance to ensure a converged solution"). Each free node moves to the centroid of its
// edge neighbours,
//   x_i <- (1/|N(i)|) sum_{j in N(i)} x_j,
// Gauss-Seidel by default: free nodes in increasing id, each using the newest positions of its
// neighbours (what node-by-node smoothers such as Mesquite's do; about twice as fast as Jacobi).
// `scheme: "jacobi"` moves every node from the previous sweep's positions instead. One sweep over
// the free nodes is one iteration; the method has converged when the largest move in a sweep is
// below `tolerance` times the typical edge length.
//
// Laplacian smoothing knows nothing of element shape or validity and can tangle a valid mesh
// (near concave boundaries, on graded meshes): that is its known failure ("fast but non-robust").
// It is the one optimizer that returns a tangled mesh, and then says so: Status::kTangled with
// the count in the reason. Metric, floor and culling play no part except that only the
// Problem's free nodes move. Quads on a curved surface are not projected back onto it.
//
// Trace: one row every `record_every` sweeps (and at the last one), with F (+infinity while the
// mesh is tangled) and the mesh's quality; the target p stops it when stop_at_target is set.
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/node_neighbourhood.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

#include <algorithm>

namespace hexshape::optimizers {
namespace {

class Laplace final : public Optimizer {
 public:
  std::string name() const override { return "laplace"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const LaplaceSettings settings = LaplaceSettings::parse(options.settings);
    const double tolerance = settings.tolerance;
    const bool jacobi = settings.scheme == "jacobi";
    const int record_every = settings.record_every;

    IterationMonitor monitor(problem, options, name());
    const int nf = problem.num_free_nodes();
    double f = problem.value(x.data());
    if (auto end = monitor.start(x.data(), f, nullptr)) return *end;

    const double move_tolerance = tolerance * problem.typical_edge();
    const NodeNeighbourhood& nodes = problem.neighbourhood();
    Eigen::VectorXd previous = jacobi ? x : Eigen::VectorXd();
    int first_tangled_sweep = 0;
    for (int sweep = 1;; ++sweep) {
      if (jacobi) previous = x;
      const double* from = jacobi ? previous.data() : x.data();
      double largest = 0.0;
      for (int i = 0; i < nf; ++i) {
        const Eigen::Vector3d centroid = nodes.neighbour_centroid(i, from);
        Eigen::Map<Eigen::Vector3d> xi(x.data() + 3 * i);
        largest = std::max(largest, (centroid - xi).norm());
        xi = centroid;
      }
      const bool converged = largest < move_tolerance;
      if (sweep % record_every == 0 || converged || sweep >= options.max_iterations) {
        f = problem.value(x.data());
        const auto stop = monitor.record(sweep, x.data(), f, nullptr);
        if (first_tangled_sweep == 0 && monitor.last_quality().tangled > 0) first_tangled_sweep = sweep;
        if (stop) return finish(problem, monitor, *stop, "", x, f, first_tangled_sweep);
      } else if (auto stop = monitor.check_limits()) {
        f = problem.value(x.data());
        return finish(problem, monitor, *stop, "", x, f, first_tangled_sweep);
      }
      if (converged)
        return finish(problem, monitor, Status::kConverged,
                      "converged: largest node move below " + std::to_string(tolerance) + " of the typical edge", x, f,
                      first_tangled_sweep);
    }
  }

 private:
  // The final summary; a tangled result overrides the status, with the count.
  static Summary finish(Problem& problem, IterationMonitor& monitor, Status status, std::string reason,
                        const Eigen::VectorXd& x, double f, int first_tangled_sweep = 0) {
    const IterateQuality q = problem.quality(x.data());
    if (q.tangled > 0) {
      std::string why = IterationMonitor::describe(status);
      if (!reason.empty()) why = reason;
      reason = std::to_string(q.tangled) + " tangled elements (Laplacian smoothing does not prevent tangling";
      if (first_tangled_sweep > 0) reason += "; first seen at sweep " + std::to_string(first_tangled_sweep);
      reason += "); stopped because: " + why;
      status = Status::kTangled;
    }
    return monitor.finish(status, std::move(reason), x.data(), f);
  }
};

}  // namespace

std::unique_ptr<Optimizer> make_laplace(const std::string&) { return std::make_unique<Laplace>(); }

}  // namespace hexshape::optimizers
