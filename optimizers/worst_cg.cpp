// worst-cg: the paper's conjugate gradient applied to a sequence of objectives that weigh the
// worst corners more and more, to minimize the worst element rather than the average.
// Stage s minimizes (1/N) sum_n (1/K) sum_k (max(mu_k, floor) / m_s)^(q_s) with q_s from
// `exponents` (default 1, 2, 4, 8, 16, 32) and m_s the largest corner distortion at the start of
// the stage (so the powers stay finite): an L^q norm of the corner distortions, which tends to
// their maximum as q grows. Each stage starts where the previous one ended; the iterate with
// the lowest worst element condition is returned. Floor and culling still apply. Each stage is
// paper-cg's minimizer on its own Objective (ProblemObjective with the stage's power); the
// Problem itself is never changed. The stages' line search is paper-cg's with its model step
// (line_search.hpp, model_step: about one F and one F + gradient per iteration instead of the
// paper's doubling) unless the boundary slides or the setting `line_search` says otherwise.
//
// When to stop: the L^q objectives are means of growing powers, which go on decreasing long
// after the worst element stopped moving (on the polycube meshes of meshes/real, 300-400
// iterations, three quarters of the run, lowered the worst condition by under 0.1 %). So a
// stage also ends when the worst condition w stalls, its excess w - 1 (the distance to the
// ideal 1) not lowered by the fraction `stall_tolerance` in `stall_iterations` iterations
// (IterationMonitor's stall test), and the sequence ends after `stall_stages` stages in a row
// that did not lower the run's best excess by that fraction (a worst element pinned by fixed
// nodes is not moved by any power). The best iterate of every stage (not its last) is carried to
// the next.
//
// Before the first stage, a few cheap sweeps over the nodes of the worst elements (condition at
// or above `presmooth_above`) move each such node to the centroid of its edge neighbours when
// that does not make the worst element around it worse (smart Laplace, colour by colour).
// Near-degenerate elements otherwise set the step length of every global iteration; measured
// on perturbed grids, the pass removes most CG iterations before the worst element is below 2.
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/node_colouring.hpp"
#include "optimizers/node_neighbourhood.hpp"
#include "optimizers/problem_minimizer.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hexshape::optimizers {
namespace {

class WorstCg final : public Optimizer {
 public:
  std::string name() const override { return "worst-cg"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const WorstCgSettings settings = WorstCgSettings::parse(options.settings);
    const int stages = settings.stages;
    const double growth = settings.growth;
    const int stage_iterations = settings.stage_iterations;
    const double stage_tolerance = settings.stage_tolerance;
    const double presmooth_above = settings.presmooth_above;
    const int presmooth_sweeps = settings.presmooth_sweeps;

    MinimizerOptions cg = paper_cg_minimizer(PaperCgSettings{}, problem);
    cg.line_search.model_step =
        settings.line_search == "model" || (settings.line_search == "auto" && !problem.options().surface);
    IterationMonitor monitor(problem, options, name());
    if (presmooth_sweeps > 0) {
      const NodeColours& colours = problem.node_colours();
      // One process: the cells' conditions are measured once and kept up to date by the moves
      // (the positions change only there). Distributed, the exchanges move the ghost nodes too,
      // so each sweep and each node measures again.
      std::vector<double> conditions;
      if (!problem.options().distribution) conditions = problem.neighbourhood().cell_conditions(x.data());
      for (int sweep = 0; sweep < presmooth_sweeps; ++sweep)
        if (presmooth(problem, colours, x, presmooth_above, conditions) == 0) break;
    }
    Eigen::VectorXd best = x;
    double best_worst = problem.quality(x.data()).max_condition;
    Summary total;
    Status status = Status::kLocalMinimum;
    std::string reason;
    const bool stall_test = settings.stall_iterations > 0;
    const double stall_factor = 1.0 - settings.stall_tolerance;
    bool stalled = false;
    int stages_without_gain = 0;
    double exponent = 1.0;
    for (int stage = 0; stage < stages; ++stage, exponent *= growth) {
      const double stage_start_worst = best_worst;
      ProblemObjective objective(problem, {exponent, exponent == 1.0 ? 1.0 : problem.max_distortion(x.data())});
      OptimizerOptions inner = options;
      inner.settings = nlohmann::json::object();
      inner.max_iterations = std::min(options.max_iterations, stage_iterations);
      inner.objective_tolerance = std::max(options.objective_tolerance, stage_tolerance);
      inner.time_limit = options.time_limit - monitor.elapsed();
      inner.first_iteration = options.first_iteration + total.iterations;
      inner.start_seconds = options.start_seconds + monitor.elapsed();
      inner.start_printed = options.start_printed || stage > 0;
      if (stall_test) {
        inner.stall_iterations = settings.stall_iterations;
        inner.stall_tolerance = settings.stall_tolerance;
      }
      // Every accepted iterate is seen here: the one with the lowest worst condition is kept (its
      // quality comes with the gradient evaluation at it, so this costs a copy per improvement).
      inner.on_iterate = [&](const double* xi) {
        if (options.on_iterate) options.on_iterate(xi);
        const double w = problem.quality(xi).max_condition;
        if (w < best_worst) {
          best_worst = w;
          std::copy(xi, xi + best.size(), best.data());
        }
      };
      const Summary s = minimize_problem(problem, objective, x, inner, cg, "paper-cg");
      append(total, s, monitor.elapsed() - s.wall_seconds);
      const double worst = s.final.max_condition;
      if (worst < best_worst) {
        best_worst = worst;
        best = x;
      }
      status = s.status;
      if (status == Status::kTargetReached || status == Status::kTimeLimit || status == Status::kInterrupted ||
          status == Status::kEvaluationLimit)
        break;
      x = best;
      stages_without_gain = best_worst - 1.0 < stall_factor * (stage_start_worst - 1.0) ? 0 : stages_without_gain + 1;
      if (stall_test && settings.stall_stages > 0 && stages_without_gain >= settings.stall_stages && stage + 1 < stages) {
        stalled = true;
        break;
      }
    }
    x = best;
    if (status != Status::kTargetReached && status != Status::kTimeLimit && status != Status::kInterrupted &&
        status != Status::kEvaluationLimit) {
      status = Status::kConverged;
      reason = stalled ? "the worst element condition stalled (stall_stages stages in a row did not lower it); the iterate with the lowest "
                         "worst element condition is kept"
                       : "all stages done; the iterate with the lowest worst element condition is kept";
    }
    const double f = problem.value(x.data());
    Summary result = monitor.finish(status, reason, x.data(), f);
    result.trace = std::move(total.trace);
    result.iterations = total.iterations;
    if (!result.trace.empty()) {
      result.initial_objective = result.trace.front().objective;
    }
    return result;
  }

 private:
  // One smart-Laplace sweep over the nodes of the cells at or above `threshold`, colour by
  // colour (node_colouring.hpp): the nodes of one colour share no cell, so they move in
  // parallel with a result independent of the thread count; distributed, each process moves its
  // own, then one halo exchange per colour. `conditions`: the condition of each cell of E at x
  // (by slot), kept up to date here, or empty (each node's cells are measured before and after
  // its trial move). Returns the number of nodes moved (all processes).
  static long presmooth(Problem& problem, const NodeColours& colours, Eigen::VectorXd& x, double threshold,
                        std::vector<double>& conditions) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const NodeNeighbourhood& nodes = problem.neighbourhood();
    const mesh::FreeNodes& free = problem.free_nodes();
    const bool kept = !conditions.empty();
    std::vector<int> bad = kept ? nodes.free_nodes_of_cells_above(conditions, threshold)
                                : nodes.free_nodes_of_cells_above(x.data(), threshold);
    for (int& i : bad) i = free.nodes[i];
    const int threads = problem.options().threads > 0 ? problem.options().threads : omp_get_max_threads();
    long moved = 0;
    for (const std::vector<int>& group : group_by_colour(bad, colours)) {
      const int n = static_cast<int>(group.size());
#pragma omp parallel num_threads(threads) if (n >= 256)
      {
        std::vector<int> slots;
        std::vector<double> after;
#pragma omp for schedule(dynamic, 64) reduction(+ : moved)
        for (int t = 0; t < n; ++t) {
          const int i = free.index[group[t]];
          const Eigen::Vector3d centroid = nodes.neighbour_centroid(i, x.data());
          const Eigen::Vector3d saved = x.segment<3>(3 * i);
          if (!kept) {
            const double before = nodes.worst_condition_around(i, x.data());
            x.segment<3>(3 * i) = centroid;
            if (nodes.worst_condition_around(i, x.data()) <= before) {
              ++moved;
            } else {
              x.segment<3>(3 * i) = saved;
            }
            continue;
          }
          // worst_condition_around's figures from the kept conditions: the worst, +infinity
          // when one is not finite; after the move every cell is measured, to be kept.
          nodes.slots_around(i, slots);
          const auto worst_of = [&](auto&& condition) {
            double worst = 0.0;
            bool finite = true;
            for (std::size_t j = 0; j < slots.size(); ++j) {
              const double c = condition(j);
              finite = finite && c < kInf;
              worst = std::max(worst, c);
            }
            return finite ? worst : kInf;
          };
          const double before = worst_of([&](std::size_t j) { return conditions[slots[j]]; });
          x.segment<3>(3 * i) = centroid;
          after.resize(slots.size());
          const double worst_after = worst_of([&](std::size_t j) { return after[j] = nodes.cell_condition(slots[j], x.data()); });
          if (worst_after <= before) {
            ++moved;
            for (std::size_t j = 0; j < slots.size(); ++j) conditions[slots[j]] = after[j];
          } else {
            x.segment<3>(3 * i) = saved;
          }
        }
      }
      problem.exchange_positions(x.data());
    }
    double total = static_cast<double>(moved);
    problem.reduction().sum(&total, 1);
    return static_cast<long>(total);
  }

  // Concatenates a stage's trace, numbering iterations and timing from the start of the run.
  static void append(Summary& total, const Summary& stage, double offset) {
    for (std::size_t i = total.trace.empty() ? 0 : 1; i < stage.trace.size(); ++i) {
      TraceRow row = stage.trace[i];
      row.iteration += total.iterations;
      row.seconds += offset;
      total.trace.push_back(row);
    }
    total.iterations += stage.iterations;
  }
};

}  // namespace

std::unique_ptr<Optimizer> make_worst_cg(const std::string&) { return std::make_unique<WorstCg>(); }

}  // namespace hexshape::optimizers
