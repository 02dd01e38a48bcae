// worst-cg's presmoothing keeps the conditions of the cells and measures again only the cells
// around a node it moves (worst_cg.cpp): it must move exactly the nodes, to exactly the places,
// of the plain rule measured in full, which is written out here one node at a time: per sweep
// the free nodes of the cells at or above the threshold, colour by colour, each moved to the
// centroid of its edge neighbours when the worst condition around it does not rise.
#include "optimizers/node_neighbourhood.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

Eigen::VectorXd presmoothed_by_the_rule(optimizers::Problem& problem, double threshold, int sweeps) {
  Eigen::VectorXd x = problem.initial_point();
  const optimizers::NodeNeighbourhood& nodes = problem.neighbourhood();
  const mesh::FreeNodes& free = problem.free_nodes();
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    std::vector<int> bad = nodes.free_nodes_of_cells_above(x.data(), threshold);
    for (int& i : bad) i = free.nodes[i];
    long moved = 0;
    for (const std::vector<int>& group : optimizers::group_by_colour(bad, problem.node_colours()))
      for (int v : group) {
        const int i = free.index[v];
        const Eigen::Vector3d centroid = nodes.neighbour_centroid(i, x.data());
        const double before = nodes.worst_condition_around(i, x.data());
        const Eigen::Vector3d saved = x.segment<3>(3 * i);
        x.segment<3>(3 * i) = centroid;
        if (nodes.worst_condition_around(i, x.data()) <= before) {
          ++moved;
        } else {
          x.segment<3>(3 * i) = saved;
        }
      }
    if (moved == 0) break;
  }
  return x;
}

TEST(Presmoothing, KeptConditionsMoveTheNodesOfTheRuleMeasuredInFull) {
  const mesh::HexMesh m = perturbed_box(12, 0.45, 8);
  for (int threads : {1, 2}) {
    optimizers::ProblemOptions p;
    p.threads = threads;
    p.p = 1.3;
    optimizers::OptimizerOptions options;
    options.max_iterations = 0;  // the presmoothing alone
    options.settings = {{"presmooth_sweeps", 3}, {"presmooth_above", 1.5}};
    OptimizerRun run = run_optimizer(m, "worst-cg", "condition", p, options);
    auto reference = optimizers::make_problem(m, "condition", p);
    const Eigen::VectorXd expected = presmoothed_by_the_rule(*reference, 1.5, 3);
    EXPECT_FALSE(expected == reference->initial_point()) << "the rule moved no node: the test checks nothing";
    EXPECT_TRUE(run.x == expected) << threads << " threads: the presmoothing is not the rule's";
  }
}

}  // namespace
}  // namespace hexshape::testing
