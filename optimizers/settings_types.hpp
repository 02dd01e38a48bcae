#pragma once
// The typed settings of every built-in optimizer: one struct each, with its defaults, a doc line
// per field, parse(json) (throws InputError "settings.<key>: ...") and IsValid(std::string*),
// both usable without a mesh. An optimizer's minimize parses its settings with the same struct,
// so the experiment spec's check and the run read them one way.
#include "optimizers/settings.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace hexshape::optimizers {

// paper-cg (paper_cg.cpp): Polak-Ribiere CG with the feasible Armijo line search.
struct PaperCgSettings {
  double armijo = 1e-4;       // c1 of the sufficient decrease test F(x + a d) <= F(x) + c1 a g.d
  int max_line_search = 50;   // trial steps per line search
  double initial_step = 0.1;  // the first step moves the fastest node by this many typical edges

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.field("armijo", s.armijo, 1e-12, 0.5);
    v.field("max_line_search", s.max_line_search, 1, 1000);
    v.field("initial_step", s.initial_step, 1e-9, 10.0);
  }
  static PaperCgSettings parse(const nlohmann::json& settings) { return parse_settings<PaperCgSettings>(settings, "paper-cg"); }
  bool IsValid(std::string* why) const { return check_fields(*this, why); }
};

// lbfgs (lbfgs.cpp): limited-memory BFGS with a feasible Armijo backtracking.
struct LbfgsSettings {
  int memory = 8;             // curvature pairs kept
  double armijo = 1e-4;       // c1 of the sufficient decrease test
  int max_line_search = 40;   // trial steps per line search
  double initial_step = 0.1;  // a steepest descent step moves the fastest node this many typical edges

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.field("memory", s.memory, 1, 100);
    v.field("armijo", s.armijo, 1e-12, 0.5);
    v.field("max_line_search", s.max_line_search, 1, 1000);
    v.field("initial_step", s.initial_step, 1e-9, 10.0);
  }
  static LbfgsSettings parse(const nlohmann::json& settings) { return parse_settings<LbfgsSettings>(settings, "lbfgs"); }
  bool IsValid(std::string* why) const { return check_fields(*this, why); }
};

// worst-cg (worst_cg.cpp): paper-cg on L^q objectives of growing q, after a presmoothing pass.
struct WorstCgSettings {
  int stages = 6;                 // objectives, with exponents 1, growth, growth^2, ...
  double growth = 2.0;            // ratio of consecutive exponents
  int stage_iterations = 300;     // iteration cap of each stage
  double stage_tolerance = 1e-9;  // relative decrease of F that ends a stage
  // A stage also ends when its worst element condition w stalls: w - 1 not lowered by the
  // fraction stall_tolerance in stall_iterations iterations (0: stages run to stage_tolerance);
  // the sequence ends after stall_stages stages in a row that did not lower the run's best that
  // way (0: all stages run; one such stage is not enough: on screw2 the next powers still gained 1 %).
  int stall_iterations = 10;
  double stall_tolerance = 1e-3;
  int stall_stages = 2;
  double presmooth_above = 5.0;   // presmooth the nodes of cells at or above this condition
  // Smart-Laplace sweeps (colour passes) before the first stage (0: none). 3: in colour order
  // two sweeps left one cell of the 100^3 benchmark grid at kappa/3 7.3 (Gauss-Seidel in node
  // order had all below 5), which doubled the shape stage's evaluations; the third sweep is
  // cheap (bad cells' nodes only) and ends where node order did (bench/README.md).
  int presmooth_sweeps = 3;
  // The stages' line search: "model" (paper-cg's feasible Armijo search, rejecting tangled
  // trials, but the step taken to the minimizer of a quadratic fitted along the line and
  // evaluated with its gradient: about one F and one F + gradient per iteration; the paper's
  // doubling while the model mispredicts; line_search.hpp, model_step), "paper" (paper-cg's
  // search as it is), or "auto": "model" with a fixed boundary, "paper" when the boundary slides.
  // With a fixed boundary "model" halved the evaluations of converged grid runs and of the real
  // meshes' runs; with --boundary slide it gave dragon_in a far better worst kappa and min SJ
  // but a two-sided surface deviation 12 % larger, past the published result's (bench/README.md,
  // evals15e), so sliding runs keep the paper's search.
  std::string line_search = "auto";

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.field("stages", s.stages, 1, 12);
    v.field("growth", s.growth, 1.1, 16.0);
    v.field("stage_iterations", s.stage_iterations, 1, 1000000);
    v.field("stage_tolerance", s.stage_tolerance, 0.0, 1.0);
    v.field("stall_iterations", s.stall_iterations, 0, 1000000);
    v.field("stall_tolerance", s.stall_tolerance, 0.0, 1.0);
    v.field("stall_stages", s.stall_stages, 0, 12);
    v.field("presmooth_above", s.presmooth_above, 1.0, 1e300);
    v.field("presmooth_sweeps", s.presmooth_sweeps, 0, 100);
    v.field("line_search", s.line_search, {"auto", "model", "paper"});
  }
  static WorstCgSettings parse(const nlohmann::json& settings) { return parse_settings<WorstCgSettings>(settings, "worst-cg"); }
  bool IsValid(std::string* why) const { return check_fields(*this, why); }
};

// laplace (laplace.cpp): Laplacian smoothing.
struct LaplaceSettings {
  double tolerance = 1e-6;             // converged when the largest move is below this many typical edges
  std::string scheme = "gauss-seidel";  // "gauss-seidel" (newest positions) or "jacobi" (previous sweep's)
  int record_every = 1;                // one trace row every this many sweeps

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.field("tolerance", s.tolerance, 0.0, 1.0);
    v.field("scheme", s.scheme, {"gauss-seidel", "jacobi"});
    v.field("record_every", s.record_every, 1, 1000000);
  }
  static LaplaceSettings parse(const nlohmann::json& settings) { return parse_settings<LaplaceSettings>(settings, "laplace"); }
  bool IsValid(std::string* why) const { return check_fields(*this, why); }
};

// smart-laplace (smart_laplace.cpp): Laplacian smoothing that keeps only moves that do no harm.
struct SmartLaplaceSettings {
  double tolerance = 1e-6;  // converged when the largest accepted move is below this many typical edges
  int record_every = 1;     // one trace row every this many sweeps

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.field("tolerance", s.tolerance, 0.0, 1.0);
    v.field("record_every", s.record_every, 1, 1000000);
  }
  static SmartLaplaceSettings parse(const nlohmann::json& settings) {
    return parse_settings<SmartLaplaceSettings>(settings, "smart-laplace");
  }
  bool IsValid(std::string* why) const { return check_fields(*this, why); }
};

// newton-colour (newton_colour.cpp): block Gauss-Seidel, a 3x3 Newton step per free node,
// colours in parallel.
struct NewtonColourSettings {
  double tolerance = 1e-9;   // converged when a sweep lowers F by less than this, relative
  int newton_steps = 1;      // Newton steps per node per visit
  double max_step = 0.5;     // a node moves at most this many of its shortest edges per step
  double armijo = 1e-4;      // c1 of the sufficient decrease test on the node's local sum
  int max_backtracks = 30;   // step halvings before the node stays

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.field("tolerance", s.tolerance, 0.0, 1.0);
    v.field("newton_steps", s.newton_steps, 1, 100);
    v.field("max_step", s.max_step, 1e-6, 10.0);
    v.field("armijo", s.armijo, 1e-12, 0.5);
    v.field("max_backtracks", s.max_backtracks, 1, 200);
  }
  static NewtonColourSettings parse(const nlohmann::json& settings) {
    return parse_settings<NewtonColourSettings>(settings, "newton-colour");
  }
  bool IsValid(std::string* why) const { return check_fields(*this, why); }
};

// nlopt:<ALGORITHM> (nlopt_optimizer.cpp, which explains each field). Some defaults depend on the
// algorithm (global algorithms get a box, AUGLAG and MLSL a local algorithm), so the struct is
// made for one: NloptSettings::parse("nlopt:LD_MMA", json).
struct NloptSettings {
  std::string optimizer;               // the name as given, for messages ("nlopt:ld_mma")
  std::string algorithm;               // NLopt's code, e.g. "LD_MMA"
  double xtol_rel = 0.0;               // step tolerance relative to the coordinates
  double xtol_edge = 1e-9;             // step tolerance in typical edges
  double ftol_rel = 1e-12;             // relative objective tolerance
  double ftol_abs = 0.0;               // absolute objective tolerance
  int max_evaluations = 0;             // 0: no limit of NLopt's own
  int vector_storage = 0;              // L-BFGS memory (0: NLopt's default)
  double initial_step = 0.1;           // the first step in typical edges
  std::string barrier = "value";       // at a tangled point: "value" (barrier_value) or "restart"
  double barrier_value = 1e25;         // F returned at a tangled point
  int max_restarts = 1000;             // restarts from the best point in all
  int max_stagnant_evaluations = 0;    // evaluations in a row without improvement (0: 1000 + 10 n)
  double bound = 0.0;                  // box around the start in typical edges (0: none; global: 0.5)
  std::string local_algorithm;         // subsidiary algorithm of AUGLAG and MLSL (default LD_LBFGS)
  int seed = 1;                        // NLopt's random seed

  // The defaults for optimizer `name` ("nlopt:<ALGORITHM>"); throws InputError for an unknown
  // algorithm.
  static NloptSettings defaults_for(const std::string& name);
  static NloptSettings parse(const std::string& name, const nlohmann::json& settings);
  bool IsValid(std::string* why) const;
  template <class Self, class V>
  static void fields(Self& s, V& v);  // nlopt_optimizer.cpp
};

// The untangling methods under optimizer names (untangle, untangle-knupp, untangle-regularized)
// take no optimizer settings: their settings are the untangling stage's (UntangleOptions).
struct NoSettings {
  template <class Self, class V>
  static void fields(Self&, V&) {}
  bool IsValid(std::string*) const { return true; }
};

}  // namespace hexshape::optimizers
