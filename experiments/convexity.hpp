#pragma once
// A numerical test of the paper's claim (Section 3) that the objective F has convex level sets,
// and of the question it leaves open (hexahedra; more than one free node).
//
// A sublevel set S_c = {x : F(x) <= c} is convex iff for all a, b in S_c the segment
// a + t (b - a), t in [0, 1], stays in S_c; all sublevel sets are convex iff F is quasi-convex:
//   F(a + t (b - a)) <= max(F(a), F(b)).
// The checker samples it two ways around a minimizer x* of F:
//   * sublevel pairs: a pool of feasible points (uniform in boxes of half-width scale 2^-s around
//     x*, s = 0 .. scales-1), `levels` levels c_l at quantiles of the pool's F values; for each
//     level, pairs with a drawn from the band (c_{l-1}, c_l] and b from S_{c_l}; the segment is
//     sampled at `segment_samples` interior points and its largest value refined by golden-section
//     search; the level tested is max(F(a), F(b)) (the smallest sublevel set holding both);
//   * random lines: through a pool point in a random direction, over the feasible interval around
//     it, F sampled densely; quasi-convex along the line iff no sample exceeds both the smallest
//     value before it and the smallest after it.
// A violation is value - level > absolute_tolerance + relative_tolerance |level|; a segment that
// leaves the domain (F = +infinity) is a violation of infinite size. The relative size of a
// violation is (value - level) / (level - F(x*)).
//
// What is known without sampling (and what the quad-1 test relies on): with ONE free node every
// corner matrix T is affine in the node's position x and so is det T (the free node is in one
// column, or is the corner itself: det [x1 - x | x2 - x | ...] is a simplex volume). Then
//   2D, every metric: kappa/2 = |T|^2 / (2 det T) is a quadratic over an affine function, convex
//       on det T > 0, and (kappa/2)^2 is the square of a positive convex function: F is convex;
//   3D, mean ratio: |T|^2 / (3 det T^(2/3)) is a sum of terms u^2 / v^p with p = 2/3 <= 1, convex.
// The hex condition number, inverse condition number and modified Winslow (p = 4/3 > 1) are not
// covered by this argument, nor is any metric with two free nodes (det T is then bilinear).
#include "experiments/node_patch.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hexshape::experiments {

// F(x), +infinity outside the domain.
using ScalarField = std::function<double(const Eigen::VectorXd&)>;

struct ConvexityOptions {
  int pool = 256;                 // feasible points kept
  int candidate_budget = 40000;   // candidates drawn to fill the pool
  int scales = 6;
  int levels = 8;
  int pairs_per_level = 16;
  int segment_samples = 16;
  int lines = 16;
  int line_samples = 96;
  double relative_tolerance = 1e-9;
  double absolute_tolerance = 1e-12;
};

// The worst point found on one segment: F(a + t (b - a)) = value against the level.
struct Violation {
  const char* test = "";  // "sublevel-pair" or "line"
  Eigen::VectorXd a, b;
  double t = 0;
  double level = 0;
  double value = 0;     // +infinity: the segment leaves the domain
  double violation = 0; // value - level (negative: inside the sublevel set with that margin)
  double relative = 0;  // violation / (level - minimum)
};

struct ConvexityReport {
  int points = 0;       // pool size reached
  double minimum = 0;   // the smallest F seen (at the minimizer unless it was not one)
  int pairs = 0, pair_violations = 0;
  int lines = 0, line_violations = 0;  // lines with at least one violation
  int left_domain = 0;  // violations where the segment left the domain (F = +infinity on it)
  // The largest finite relative violation found by each test (also when within tolerance: then
  // it is the closest approach).
  std::optional<Violation> worst_pair, worst_line;
  // The violation (of either kind, finite or not) at the lowest level above the minimum.
  std::optional<Violation> lowest;
  bool sublevel_convex() const { return pair_violations == 0; }
  bool line_quasiconvex() const { return line_violations == 0; }
};

// `minimizer` is a point of the domain where F is (near) minimal, `scale` the half-width of the
// largest sampling box (the domain's size), `rng` the only source of randomness.
ConvexityReport check_sublevel_convexity(const ScalarField& f, const Eigen::VectorXd& minimizer, double scale,
                                         const ConvexityOptions& options, mesh::SplitMix64& rng);

// The convexity study on random node patches.
//   {"type": "convexity",
//    "trials": 200,        random boundary configurations per case (default 12)
//    "seed": 1,            (default 1)
//    "metrics": [...],     registry metrics (default: all)
//    "cases": ["quad-1", "hex-1", "quad-2", "hex-2"],  (default: all)
//    "amplitude": 0.3,     fixed-node offsets, uniform in [-a, a] per coordinate, unit spacing
//    "multistart": 8,      extra minimizations per patch and metric (from random feasible points
//                          within 1 of the minimizer, and from the ends of the lowest violation),
//                          to count distinct local minima
//    "options": {"pool", "levels", "pairs_per_level", "segment_samples", "lines", "line_samples",
//                "relative_tolerance"},   (ConvexityOptions; defaults above)
//    "name": "convexity"}  output file stem
// Trial t of a case uses the patch drawn from SplitMix64(mix(seed, case, t)); every metric sees the
// same patch and the same sample stream, so results are comparable across metrics and do not
// depend on the thread count.
struct ConvexitySpec {
  std::string name = "convexity";
  int trials = 12;
  std::uint64_t seed = 1;
  std::vector<std::string> metrics;
  std::vector<PatchKind> cases;
  double amplitude = 0.3;
  int multistart = 8;
  ConvexityOptions options;
};

ConvexitySpec parse_convexity_spec(const nlohmann::json& spec);

// JSON: the spec, "summary" (one row per case and metric: trials, sublevel_convex, line_quasiconvex,
// convex (both), fraction_convex, fraction_convex_first_12, violation counts, "worst" (the largest
// finite relative violation, or the closest approach when there is none) and "lowest" (the
// violation at the lowest level above the minimum), each with a re-runnable segment spec (below)
// under "spec" when it is a violation, several_local_minima (patches where the multistart found
// more than one local minimum) with an example), and "per_trial".
nlohmann::json run_convexity(const ConvexitySpec& spec);
nlohmann::json run_convexity(const nlohmann::json& spec);

// Writes <name>.json, <name>.csv (the summary), and for each case and metric with a violation
// <name>-counterexample-<case>-<metric>.json (the worst) and <name>-lowest-<case>-<metric>.json,
// segment specs that re-run them; returns the paths.
std::vector<std::filesystem::path> write_convexity(const nlohmann::json& result, const std::filesystem::path& dir);

// Re-evaluates one segment: the saved counterexamples are specs of this type.
//   {"type": "segment", "case": "hex-2", "metric": "condition",
//    "nodes": [[x, y(, z)] ...],   every node of the patch (free ones are replaced by a / b)
//    "a": [...], "b": [...],       free-node coordinates (dimension of the case)
//    "samples": 201,               (default 201)
//    "found": {...}}               free-form: what the search that found it reported
// Result: F(a), F(b), level = max, t [samples], F [samples] (null: infeasible), the largest
// interior value, violation and relative violation (against F at the patch's minimizer).
struct SegmentSpec {
  std::string name = "segment";
  PatchKind kind = PatchKind::Quad1;
  std::string metric = "condition";
  NodePatch patch;
  Eigen::VectorXd a, b;
  int samples = 201;
};

SegmentSpec parse_segment_spec(const nlohmann::json& spec);
nlohmann::json run_segment(const SegmentSpec& spec);
nlohmann::json run_segment(const nlohmann::json& spec);
std::vector<std::filesystem::path> write_segment(const nlohmann::json& result, const std::filesystem::path& dir);

}  // namespace hexshape::experiments
