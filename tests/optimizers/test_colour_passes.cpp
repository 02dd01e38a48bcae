// The node colours of the colour passes (node_colouring.hpp) and the passes over them: worst-cg's
// presmoothing and the scaled-Jacobian polish. Colours: no two nodes of one colour share a cell,
// and a piece of a partitioned mesh gets the whole mesh's colours. Passes: the same bits for any
// thread count, and the polish of the pieces (threads playing processes, exchanging positions
// and reducing through a barrier, as MPI ranks do) is the polish of the whole mesh, bit for bit.
#include "mesh/element_geometry.hpp"
#include "metrics/quality.hpp"
#include "optimizers/node_colouring.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/sj_polish.hpp"
#include "optimizers/untangle.hpp"
#include "parallel/partition.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"
#include "tests/optimizers/test_untangle_meshes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <barrier>
#include <set>
#include <stdexcept>
#include <thread>

namespace hexshape::testing {
namespace {

template <int K>
void expect_valid_colouring(const mesh::CellMesh<K>& m, const optimizers::NodeColours& colours) {
  ASSERT_EQ(static_cast<int>(colours.colour.size()), m.num_points());
  for (int c = 0; c < m.num_cells(); ++c) {
    std::set<int> seen;
    for (int v : m.cells[c]) {
      ASSERT_GE(colours.colour[v], 0) << "node " << v;
      ASSERT_LT(colours.colour[v], colours.count);
      EXPECT_TRUE(seen.insert(colours.colour[v]).second) << "two nodes of cell " << c << " share colour " << colours.colour[v];
    }
  }
}

TEST(NodeColours, NoTwoNodesOfOneColourShareACell) {
  const mesh::HexMesh hexes = perturbed_box(7, 0.3, 1);
  const optimizers::NodeColours h = optimizers::mesh_node_colours<8>(hexes.cells, hexes.num_points(), nullptr);
  expect_valid_colouring(hexes, h);
  // A structured grid needs 8 (a cell's nodes); the hash order costs a few more, not many.
  EXPECT_GE(h.count, 8);
  EXPECT_LE(h.count, 16);
  const mesh::QuadMesh quads = mesh::structured_rectangle(9, 7);
  const optimizers::NodeColours q = optimizers::mesh_node_colours<4>(quads.cells, quads.num_points(), nullptr);
  expect_valid_colouring(quads, q);
  EXPECT_GE(q.count, 4);
  EXPECT_LE(q.count, 9);
}

// Threads playing the processes of a partitioned mesh: reductions and the halo exchange meet at
// a barrier; the exchange goes through the whole mesh's point array, by global node id.
// Threads playing processes. Every collective first checks that all ranks make the same call
// (kind and count), as MPI needs: on a mismatch the test fails and every later collective returns
// at once, so the threads end instead of waiting at each other's barriers.
class Ranks {
 public:
  explicit Ranks(int n, int nodes) : n_(n), calls_(n), slots_(n), word_slots_(n), points_(3, nodes), barrier_(n) {}

  template <int K>
  class Group final : public optimizers::ProcessGroup {
   public:
    Group(Ranks& ranks, int rank, const parallel::Piece<K>& piece) : ranks_(ranks), rank_(rank), piece_(piece) {}
    int rank() const override { return rank_; }
    int size() const override { return ranks_.n_; }
    void sum(double* values, int count) const override { ranks_.combine(rank_, values, count, false); }
    void max(double* values, int count) const override { ranks_.combine(rank_, values, count, true); }
    void sum_words(std::int64_t* words, int count) const override { ranks_.combine_words(rank_, words, count); }
    void exchange(Eigen::Matrix3Xd& points) const override {
      if (!ranks_.agree(rank_, {0, 0})) return;
      const int nodes = static_cast<int>(piece_.global_node.size());
      for (int v = 0; v < nodes; ++v)
        if (piece_.node_owner[v] == rank_) ranks_.points_.col(piece_.global_node[v]) = points.col(v);
      ranks_.barrier_.arrive_and_wait();
      for (int v = 0; v < nodes; ++v)
        if (piece_.node_owner[v] != rank_) points.col(v) = ranks_.points_.col(piece_.global_node[v]);
      ranks_.barrier_.arrive_and_wait();
    }

   private:
    Ranks& ranks_;
    int rank_;
    const parallel::Piece<K>& piece_;
  };

 private:
  // Whether every rank makes this call (kind, count); false from the first mismatch on.
  bool agree(int rank, std::pair<int, int> call) {
    if (mismatched_) return false;
    calls_[rank] = call;
    barrier_.arrive_and_wait();
    const bool same = std::all_of(calls_.begin(), calls_.end(), [&](const auto& c) { return c == calls_[0]; });
    barrier_.arrive_and_wait();
    if (same) return true;
    if (rank == 0) {
      mismatched_ = true;
      ADD_FAILURE() << "the ranks made different collective calls";
    }
    barrier_.arrive_and_wait();
    return false;
  }

  void combine(int rank, double* values, int count, bool take_max) {
    if (!agree(rank, {take_max ? 2 : 1, count})) return;
    slots_[rank].assign(values, values + count);
    barrier_.arrive_and_wait();
    for (int i = 0; i < count; ++i) {
      double r = slots_[0][i];
      for (int k = 1; k < n_; ++k) r = take_max ? std::max(r, slots_[k][i]) : r + slots_[k][i];
      values[i] = r;
    }
    barrier_.arrive_and_wait();
  }

  void combine_words(int rank, std::int64_t* words, int count) {
    if (!agree(rank, {3, count})) return;
    word_slots_[rank].assign(words, words + count);
    barrier_.arrive_and_wait();
    for (int i = 0; i < count; ++i) {
      std::int64_t r = 0;
      for (int k = 0; k < n_; ++k) r += word_slots_[k][i];
      words[i] = r;
    }
    barrier_.arrive_and_wait();
  }

  int n_;
  std::vector<std::pair<int, int>> calls_;
  std::atomic<bool> mismatched_ = false;
  std::vector<std::vector<double>> slots_;
  std::vector<std::vector<std::int64_t>> word_slots_;
  Eigen::Matrix3Xd points_;
  std::barrier<> barrier_;
};

template <int K>
std::shared_ptr<optimizers::Distribution> distribution_of(const parallel::Piece<K>& piece, int rank,
                                                          std::shared_ptr<const optimizers::ProcessGroup> group) {
  auto d = std::make_shared<optimizers::Distribution>();
  d->group = std::move(group);
  d->own_cells = piece.own_cells;
  d->global_node = piece.global_node;
  d->global_cell = piece.global_cell;
  d->owned.resize(piece.node_owner.size());
  for (std::size_t v = 0; v < piece.node_owner.size(); ++v) d->owned[v] = piece.node_owner[v] == rank;
  return d;
}

// Runs work(rank, piece, distribution) on `parts` threads over the METIS pieces of m.
template <int K, class Work>
void on_pieces(const mesh::CellMesh<K>& m, int parts, std::vector<parallel::Piece<K>>& pieces, Work&& work) {
  const parallel::Partition partition = parallel::partition_cells(m, parts);
  pieces.clear();
  for (int p = 0; p < parts; ++p) pieces.push_back(parallel::make_piece(m, partition, p));
  Ranks ranks(parts, m.num_points());
  std::vector<std::thread> threads;
  for (int p = 0; p < parts; ++p)
    threads.emplace_back([&, p] {
      auto group = std::make_shared<Ranks::Group<K>>(ranks, p, pieces[p]);
      work(p, pieces[p], distribution_of(pieces[p], p, group));
    });
  for (auto& t : threads) t.join();
}

TEST(NodeColours, APieceGetsTheWholeMeshsColours) {
  const mesh::HexMesh m = perturbed_box(8, 0.3, 5);
  const optimizers::NodeColours whole = optimizers::mesh_node_colours<8>(m.cells, m.num_points(), nullptr);
  for (int parts : {2, 3}) {
    std::vector<parallel::Piece<8>> pieces;
    std::vector<optimizers::NodeColours> colours(parts);
    on_pieces(m, parts, pieces, [&](int p, parallel::Piece<8>& piece, std::shared_ptr<optimizers::Distribution> d) {
      colours[p] = optimizers::mesh_node_colours<8>(piece.mesh.cells, piece.mesh.num_points(), d.get());
    });
    for (int p = 0; p < parts; ++p) {
      EXPECT_EQ(colours[p].count, whole.count);
      EXPECT_GE(colours[p].exchanges, 1);
      for (std::size_t v = 0; v < pieces[p].global_node.size(); ++v)
        ASSERT_EQ(colours[p].colour[v], whole.colour[pieces[p].global_node[v]]) << parts << " parts, piece " << p << ", node " << v;
    }
  }
}

TEST(ColourPasses, ThePolishIsTheSameForAnyThreadCount) {
  const mesh::HexMesh input = perturbed_box(10, 0.35, 4);
  mesh::HexMesh one = input, two = input;
  optimizers::SjPolishOptions o;
  o.threads = 1;
  const optimizers::SjPolishReport r1 = optimizers::polish_scaled_jacobian(one, o);
  o.threads = 2;
  const optimizers::SjPolishReport r2 = optimizers::polish_scaled_jacobian(two, o);
  EXPECT_GT(r1.moves, 0);
  EXPECT_EQ(r1.moves, r2.moves);
  EXPECT_EQ(r1.visits, r2.visits);
  EXPECT_EQ(r1.sweeps, r2.sweeps);
  EXPECT_TRUE(one.points == two.points) << "the polish depends on the thread count";
}

// The pieces polished together end where the whole mesh does, with the visit caps binding (the
// cut by worst cell and global id is the same set on the pieces as on the whole mesh).
TEST(ColourPasses, ThePolishOfThePiecesIsThePolishOfTheWholeMesh) {
  const mesh::HexMesh input = perturbed_box(9, 0.35, 6);
  for (const long cap : {40L, 100000L}) {
    optimizers::SjPolishOptions o;
    o.threads = 1;
    o.max_visits_per_sweep = static_cast<int>(cap);
    o.max_visits = 3 * cap;
    mesh::HexMesh whole = input;
    const optimizers::SjPolishReport w = optimizers::polish_scaled_jacobian(whole, o);
    EXPECT_GT(w.moves, 0);
    if (cap == 40) {
      EXPECT_EQ(w.visits, 120);
    }
    std::vector<parallel::Piece<8>> pieces;
    std::vector<optimizers::SjPolishReport> reports(3);
    on_pieces(input, 3, pieces, [&](int p, parallel::Piece<8>& piece, std::shared_ptr<optimizers::Distribution> d) {
      optimizers::SjPolishOptions po = o;
      po.distribution = d;
      reports[p] = optimizers::polish_scaled_jacobian(piece.mesh, po);
    });
    for (int p = 0; p < 3; ++p) {
      EXPECT_EQ(reports[p].moves, w.moves);
      EXPECT_EQ(reports[p].visits, w.visits);
      EXPECT_EQ(reports[p].sweeps, w.sweeps);
      EXPECT_EQ(reports[p].min_sj_after, w.min_sj_after);
      EXPECT_EQ(reports[p].worst_condition_after, w.worst_condition_after);
      for (std::size_t v = 0; v < pieces[p].global_node.size(); ++v)
        ASSERT_TRUE(pieces[p].mesh.points.col(v) == whole.points.col(pieces[p].global_node[v]))
            << "cap " << cap << ", piece " << p << ", local node " << v;
    }
  }
}

TEST(ColourPasses, WorstCgsPresmoothingIsTheSameForAnyThreadCount) {
  const mesh::HexMesh m = perturbed_box(12, 0.45, 8);
  optimizers::OptimizerOptions options;
  options.max_iterations = 3;
  options.settings = {{"presmooth_sweeps", 2}, {"presmooth_above", 1.5}, {"stages", 1}, {"stage_iterations", 1}};
  optimizers::ProblemOptions p1, p2;
  p1.threads = 1;
  p2.threads = 2;
  p1.p = p2.p = 1.3;
  OptimizerRun one = run_optimizer(m, "worst-cg", "condition", p1, options);
  OptimizerRun two = run_optimizer(m, "worst-cg", "condition", p2, options);
  EXPECT_EQ(one.summary.final.tangled, 0);
  EXPECT_LT(one.summary.final.max_condition, metrics::summarize(m).condition.max);
  EXPECT_TRUE(one.x == two.x) << "the presmoothing (or the stage after it) depends on the thread count";
  // The presmoothing moved nodes: without it the run ends elsewhere.
  options.settings["presmooth_sweeps"] = 0;
  EXPECT_FALSE(run_optimizer(m, "worst-cg", "condition", p1, options).x == one.x);
}

// The default run (worst-cg's presmoothing, then the polish) colours the mesh once: both passes
// sweep the colours of one NodeColourCache, and a cache filled beforehand with the colouring
// gives the run's result bit for bit.
TEST(NodeColours, ARunColoursTheMeshOnce) {
  const mesh::HexMesh input = perturbed_box(10, 0.4, 3);
  optimizers::OptimizeRequest request;
  optimizers::apply(optimizers::preset("fast"), request);
  request.problem.threads = 2;
  request.options.settings = {{"presmooth_above", 1.5}};
  request.options.target_budget = 0;  // stopped at p, so the polish has nodes to move
  mesh::HexMesh computed = input;
  const long before = optimizers::node_colourings();
  const optimizers::OptimizeResult r = optimizers::optimize(computed, request);
  EXPECT_EQ(optimizers::node_colourings() - before, 1);
  ASSERT_TRUE(r.sj_polish);
  EXPECT_GT(r.sj_polish->moves, 0);

  auto cache = std::make_shared<optimizers::NodeColourCache>();
  EXPECT_FALSE(cache->computed());
  cache->colours<8>(input.cells, input.num_points(), nullptr);
  EXPECT_TRUE(cache->computed());
  request.problem.colours = cache;
  mesh::HexMesh injected = input;
  const long filled = optimizers::node_colourings();
  optimizers::optimize(injected, request);
  EXPECT_EQ(optimizers::node_colourings(), filled);
  EXPECT_TRUE(injected.points == computed.points) << "the shared colouring changed the result";
  // The colours of another mesh are refused, not handed out.
  const mesh::HexMesh other = perturbed_box(6, 0.3, 3);
  EXPECT_THROW(cache->colours<8>(other.cells, other.num_points(), nullptr), std::logic_error);
}

// The polish measures only the cells around the nodes that moved after a sweep: its final
// figures are still those of the whole polished mesh.
TEST(ColourPasses, ThePolishsFiguresAreThoseOfThePolishedMesh) {
  mesh::HexMesh m = perturbed_box(10, 0.35, 2);
  optimizers::SjPolishOptions o;
  o.threads = 2;
  o.max_visits_per_sweep = 60;  // several sweeps, each moving a few nodes
  o.max_visits = 300;
  const optimizers::SjPolishReport r = optimizers::polish_scaled_jacobian(m, o);
  EXPECT_GE(r.sweeps, 3);
  EXPECT_GT(r.moves, 0);
  const metrics::QualitySummary after = metrics::summarize(m);
  EXPECT_NEAR(r.min_sj_after, after.scaled_jacobian.min, 1e-12);
  EXPECT_NEAR(r.worst_condition_after, after.condition.max, 1e-9);
  EXPECT_GT(r.min_sj_after, r.min_sj_before);
}

// The shape stage on the pieces (L-BFGS, then paper-cg: F, the gradients and every dot product
// and decision of the minimizer reduced) ends at the single process's iterate bit for bit: the
// sums are exact (exact_sum.hpp) and a node's gradient adds its cells in the whole mesh's order.
// With rounded sums the iterates parted after a few iterations (bench/README.md).
TEST(ExactReductions, TheShapeStageOfThePiecesIsTheSingleProcesssBitForBit) {
  const mesh::HexMesh input = perturbed_box(7, 0.35, 8);
  for (const std::string optimizer : {"lbfgs", "paper-cg"}) {
    optimizers::ProblemOptions po;
    po.threads = 2;
    po.cull = false;
    optimizers::OptimizerOptions oo;
    oo.max_iterations = 15;
    oo.stop_at_target = false;
    auto whole = optimizers::make_problem(input, "condition", po);
    Eigen::VectorXd x = whole->initial_point();
    const optimizers::Summary w = optimizers::make_optimizer(optimizer)->minimize(*whole, x, oo);
    const Eigen::Matrix3Xd expected = whole->points_at(x.data());
    EXPECT_GE(w.iterations, 5) << optimizer;  // paper-cg converges in 7
    for (int parts : {2, 3}) {
      std::vector<parallel::Piece<8>> pieces;
      std::vector<Eigen::Matrix3Xd> result(parts);
      std::vector<optimizers::Summary> summaries(parts);
      on_pieces(input, parts, pieces, [&](int p, parallel::Piece<8>& piece, std::shared_ptr<optimizers::Distribution> d) {
        optimizers::ProblemOptions piece_options = po;
        piece_options.threads = 1;
        piece_options.distribution = d;
        auto problem = optimizers::make_problem(piece.mesh, "condition", piece_options);
        Eigen::VectorXd xp = problem->initial_point();
        summaries[p] = optimizers::make_optimizer(optimizer)->minimize(*problem, xp, oo);
        result[p] = problem->points_at(xp.data());
      });
      for (int p = 0; p < parts; ++p) {
        EXPECT_EQ(summaries[p].iterations, w.iterations) << optimizer << ", " << parts << " parts";
        EXPECT_EQ(summaries[p].final_objective, w.final_objective) << optimizer << ", " << parts << " parts";
        for (std::size_t v = 0; v < pieces[p].global_node.size(); ++v)
          ASSERT_TRUE(result[p].col(v) == expected.col(pieces[p].global_node[v]))
              << optimizer << ", " << parts << " parts, piece " << p << ", node " << pieces[p].global_node[v];
      }
    }
  }
}

// A piece that owns no free node (a 2x2x2 box has one, owned by one of the three parts) has an
// empty gradient, whose data() is null; it must still make the reductions of a gradient
// evaluation with the others (it took the value-only path, and MPI failed: MPI_ERR_TRUNCATE).
TEST(ExactReductions, APieceOwningNoFreeNodeMakesTheSameReductions) {
  const mesh::HexMesh input = perturbed_box(2, 0.3, 4);
  optimizers::ProblemOptions po;
  po.threads = 1;
  po.cull = false;
  optimizers::OptimizerOptions oo;
  oo.max_iterations = 5;
  oo.stop_at_target = false;
  auto whole = optimizers::make_problem(input, "condition", po);
  ASSERT_EQ(whole->num_variables(), 3);
  Eigen::VectorXd x = whole->initial_point();
  const optimizers::Summary w = optimizers::make_optimizer("paper-cg")->minimize(*whole, x, oo);
  const Eigen::Matrix3Xd expected = whole->points_at(x.data());
  std::vector<parallel::Piece<8>> pieces;
  std::vector<int> variables(3);
  std::vector<optimizers::Summary> summaries(3);
  std::vector<Eigen::Matrix3Xd> result(3);
  on_pieces(input, 3, pieces, [&](int p, parallel::Piece<8>& piece, std::shared_ptr<optimizers::Distribution> d) {
    optimizers::ProblemOptions piece_options = po;
    piece_options.distribution = d;
    auto problem = optimizers::make_problem(piece.mesh, "condition", piece_options);
    variables[p] = problem->num_variables();
    Eigen::VectorXd xp = problem->initial_point();
    summaries[p] = optimizers::make_optimizer("paper-cg")->minimize(*problem, xp, oo);
    result[p] = problem->points_at(xp.data());
  });
  EXPECT_EQ(std::count(variables.begin(), variables.end(), 0), 2);
  for (int p = 0; p < 3; ++p) {
    EXPECT_EQ(summaries[p].iterations, w.iterations);
    EXPECT_EQ(summaries[p].final_objective, w.final_objective);
    for (std::size_t v = 0; v < pieces[p].global_node.size(); ++v)
      ASSERT_TRUE(result[p].col(v) == expected.col(pieces[p].global_node[v])) << "piece " << p << ", node " << pieces[p].global_node[v];
  }
}

// Untangling on the pieces (Knupp's and the regularized method, L-BFGS with the strong Wolfe
// search, beta from the mean |det|) ends where the single process does, bit for bit.
TEST(ExactReductions, UntanglingThePiecesIsUntanglingTheWholeMesh) {
  const mesh::HexMesh input = tangled_box(6, 0.9, 42);
  ASSERT_GT(optimizers::count_tangled(input), 0);
  for (const auto method : {optimizers::UntangleMethod::kKnupp, optimizers::UntangleMethod::kRegularized}) {
    optimizers::UntangleOptions u;
    u.method = method;
    u.threads = 2;
    mesh::HexMesh whole = input;
    const optimizers::UntangleResult w = optimizers::untangle(whole, u);
    ASSERT_TRUE(w.success());
    std::vector<parallel::Piece<8>> pieces;
    std::vector<optimizers::UntangleResult> results(3);
    on_pieces(input, 3, pieces, [&](int p, parallel::Piece<8>& piece, std::shared_ptr<optimizers::Distribution> d) {
      optimizers::UntangleOptions pu = u;
      pu.threads = 1;
      pu.distribution = d;
      results[p] = optimizers::untangle(piece.mesh, pu);
    });
    for (int p = 0; p < 3; ++p) {
      EXPECT_EQ(results[p].summary.iterations, w.summary.iterations);
      EXPECT_EQ(results[p].summary.evaluations, w.summary.evaluations);
      for (std::size_t v = 0; v < pieces[p].global_node.size(); ++v)
        ASSERT_TRUE(pieces[p].mesh.points.col(v) == whole.points.col(pieces[p].global_node[v]))
            << optimizers::to_string(method) << ", piece " << p << ", node " << pieces[p].global_node[v];
    }
  }
}

// A quad's reference normals are the whole mesh's (the total vector area of a planar mesh, the
// vertex areas of a curved one: optimizers/untangle_problem.hpp), so untangling the pieces of a
// tangled quad mesh, planar in a tilted plane or curved, ends where the single process does.
TEST(ExactReductions, UntanglingThePiecesOfAQuadMeshIsUntanglingTheWholeMesh) {
  mesh::QuadMesh tilted = tangled_rectangle(8, 0.9, 11);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  tilted.points = (R * tilted.points).colwise() + Eigen::Vector3d(3, -1, 2);
  mesh::QuadMesh curved = tangled_rectangle(8, 0.9, 12);
  for (int v = 0; v < curved.num_points(); ++v)
    curved.points(2, v) = 0.4 * (curved.points(0, v) * curved.points(0, v) + curved.points(1, v) * curved.points(1, v));
  for (const auto& [label, input] : {std::pair{"tilted", tilted}, std::pair{"curved", curved}}) {
    const int tangled = optimizers::count_tangled(input);
    ASSERT_GT(tangled, 0) << label;
    optimizers::UntangleOptions u;
    u.threads = 2;
    mesh::QuadMesh whole = input;
    const optimizers::UntangleResult w = optimizers::untangle(whole, u);
    ASSERT_TRUE(w.success()) << label;
    for (int parts : {2, 3}) {
      std::vector<parallel::Piece<4>> pieces;
      std::vector<optimizers::UntangleResult> results(parts);
      std::vector<int> counted(parts);
      on_pieces(input, parts, pieces, [&](int p, parallel::Piece<4>& piece, std::shared_ptr<optimizers::Distribution> d) {
        counted[p] = optimizers::count_tangled(piece.mesh, d);
        optimizers::UntangleOptions pu = u;
        pu.threads = 1;
        pu.distribution = d;
        results[p] = optimizers::untangle(piece.mesh, pu);
      });
      for (int p = 0; p < parts; ++p) {
        EXPECT_EQ(counted[p], tangled) << label << ", " << parts << " parts";
        EXPECT_EQ(results[p].summary.iterations, w.summary.iterations) << label << ", " << parts << " parts";
        EXPECT_EQ(results[p].summary.evaluations, w.summary.evaluations) << label << ", " << parts << " parts";
        for (std::size_t v = 0; v < pieces[p].global_node.size(); ++v)
          ASSERT_TRUE(pieces[p].mesh.points.col(v) == whole.points.col(pieces[p].global_node[v]))
              << label << ", " << parts << " parts, piece " << p << ", node " << pieces[p].global_node[v];
      }
    }
  }
}

}  // namespace
}  // namespace hexshape::testing
