#include "optimizers/untangle.hpp"

#include "mesh/error.hpp"
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/minimizer.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/untangle_stages.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <set>

namespace hexshape::optimizers {
namespace {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

bool better(const CornerCheck& a, const CornerCheck& b) {
  if (a.tangled_cells != b.tangled_cells) return a.tangled_cells < b.tangled_cells;
  return a.min_determinant > b.min_determinant;
}

// The settings each method reads (its SettingsReader rejects any other key).
const std::set<std::string> kKnuppKeys = {"beta", "exponent", "retries", "patience"};
const std::set<std::string> kRegularizedKeys = {"metric", "epsilon", "inner_iterations", "patience", "smooth_iterations"};

// The settings of one method: the object itself for a named method. For auto, either
// {"knupp": {...}, "regularized": {...}}, or flat keys, each given to the methods that read it.
nlohmann::json settings_for(const UntangleOptions& options, UntangleMethod method) {
  const nlohmann::json& all = options.settings;
  if (!all.is_object()) throw InputError("untangle settings: expected a JSON object");
  const std::string name = to_string(method);
  const std::set<std::string>& keys = method == UntangleMethod::kKnupp ? kKnuppKeys : kRegularizedKeys;
  if (options.method != UntangleMethod::kAuto) {
    for (const auto& [key, value] : all.items())
      if (!keys.count(key)) throw InputError("untangle settings." + key + ": unknown setting for untangle " + name);
    return all;
  }
  nlohmann::json mine = nlohmann::json::object();
  for (const auto& [key, value] : all.items()) {
    if (key == "knupp" || key == "regularized") {
      if (key == name) mine.update(value.is_object() ? value : throw InputError("untangle settings." + key + ": expected an object"));
      continue;
    }
    if (!kKnuppKeys.count(key) && !kRegularizedKeys.count(key))
      throw InputError("untangle settings." + key + ": unknown setting for untangle auto");
    if (keys.count(key)) mine[key] = value;
  }
  return mine;
}

// after_iteration as the minimizer's callback (the start, iteration 0, is not an iteration).
class UntangleCallback final : public MinimizerCallback {
 public:
  explicit UntangleCallback(const UntangleIterationTest& test) : test_(test) {}
  std::optional<Status> operator()(const IterationState& s) override {
    if (s.iteration == 0 || !test_ || !test_(s.x, s.value)) return std::nullopt;
    return Status::kConverged;  // the stage reads its own reason from what the test saw
  }

 private:
  const UntangleIterationTest& test_;
};

}  // namespace

double minimize_untangling(UntangleProblem& problem, Eigen::VectorXd& x, int max_iterations, double relative_decrease,
                           const UntangleIterationTest& after_iteration) {
  MinimizerOptions options;
  options.direction.type = DirectionType::kLbfgs;
  options.direction.memory = 8;
  options.direction.curvature_ratio = 1e-12;
  options.line_search.type = LineSearchType::kStrongWolfe;
  options.line_search.armijo = 1e-4;
  options.line_search.curvature = 0.9;
  options.line_search.max_trials = 30;
  options.initial_step_length = 0.1 * problem.typical_edge();
  options.max_iterations = max_iterations;
  options.value_lower_bound = 0.0;
  options.relative_decrease = relative_decrease;
  UntangleCallback callback(after_iteration);
  MinimizerSummary summary;
  Solve(options, problem, x, &callback, &summary);
  return summary.final_value;
}

UntangleRun::UntangleRun(UntangleProblem& problem, const UntangleOptions& options, const Eigen::VectorXd& start)
    : problem_(problem), options_(options), start_(std::chrono::steady_clock::now()), best_(start) {
  best_check_ = problem.check(start.data());
}

double UntangleRun::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

StageRecorder::StageRecorder(UntangleRun& run, std::string method)
    : run_(run),
      method_(std::move(method)),
      start_(run.elapsed()),
      evaluations0_(run.problem().evaluations()),
      iterations0_(run.iterations()) {}

Summary StageRecorder::finish(Status status, const CornerCheck& check) const {
  Summary stage;
  stage.optimizer = method_;
  stage.status = status;
  stage.iterations = run_.iterations() - iterations0_;
  stage.evaluations = stage.gradient_evaluations = run_.problem().evaluations() - evaluations0_;
  stage.wall_seconds = run_.elapsed() - start_;
  stage.final.tangled = check.tangled_cells;
  return stage;
}

CornerCheck UntangleRun::observe(const Eigen::VectorXd& x) {
  ++iterations_;
  const CornerCheck check = problem_.check(x.data());
  if (better(check, best_check_)) {
    best_check_ = check;
    best_ = x;
  }
  return check;
}

std::optional<Status> UntangleRun::limit() const {
  bool interrupted = options_.interrupt && options_.interrupt->load(std::memory_order_relaxed);
  bool out_of_time = elapsed() > options_.time_limit;
  if (const Reduction& reduce = problem_.reduction(); reduce.distributed()) {
    // One process's clock or signal stops every process at the same iteration.
    double flags[2] = {interrupted ? 1.0 : 0.0, out_of_time ? 1.0 : 0.0};
    reduce.max(flags, 2);
    interrupted = flags[0] > 0.0;
    out_of_time = flags[1] > 0.0;
  }
  if (interrupted) return Status::kInterrupted;
  if (out_of_time) return Status::kTimeLimit;
  if (iterations_ >= options_.max_iterations) return Status::kIterationLimit;
  return std::nullopt;
}

void UntangleRun::progress(const std::string& method, const CornerCheck& check, double objective, bool force) {
  if (!options_.progress) return;
  const double now = elapsed();
  if (!force && now - last_progress_ < 0.5) return;
  last_progress_ = now;
  std::fprintf(stderr, "  untangle %-11s iteration %5d  F %.6g  tangled %d  negative corners %d  min det %.3g  %.2f s\n",
               method.c_str(), iterations_, objective, check.tangled_cells, check.negative_corners,
               check.min_determinant, now);
}

std::string to_string(UntangleMethod m) {
  switch (m) {
    case UntangleMethod::kAuto: return "auto";
    case UntangleMethod::kKnupp: return "knupp";
    case UntangleMethod::kRegularized: return "regularized";
  }
  return "auto";
}

UntangleMethod parse_untangle_method(const std::string& text) {
  if (text == "auto") return UntangleMethod::kAuto;
  if (text == "knupp") return UntangleMethod::kKnupp;
  if (text == "regularized") return UntangleMethod::kRegularized;
  throw InputError("untangle method: expected 'auto', 'knupp' or 'regularized', got '" + text + "'");
}

std::string outcome(const UntangleResult& r) {
  switch (r.summary.status) {
    case Status::kConverged: return r.before.tangled_cells == 0 ? "already-untangled" : "untangled";
    case Status::kFailed: return r.stuck_cells > 0 ? "impossible" : "stalled";
    default: return to_string(r.summary.status);
  }
}

namespace {

// A method's outcome in words (the `status` of a stage in the JSON).
std::string stage_outcome(const Summary& s) {
  switch (s.status) {
    case Status::kConverged: return "untangled";
    case Status::kFailed: return "stalled";
    default: return to_string(s.status);
  }
}

}  // namespace

template <int K>
UntangleResult untangle(mesh::CellMesh<K>& mesh, const UntangleOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  // Every method's settings are checked before anything runs, so a typo is an error even on a
  // mesh that needs no untangling.
  std::vector<UntangleMethod> methods;
  if (options.method == UntangleMethod::kAuto) methods = {UntangleMethod::kRegularized, UntangleMethod::kKnupp};
  else methods = {options.method};
  std::vector<nlohmann::json> settings;
  for (UntangleMethod m : methods) settings.push_back(settings_for(options, m));

  std::unique_ptr<UntangleProblem> problem = make_untangle_problem(mesh, options.threads, options.surface, options.distribution);
  Eigen::VectorXd x = problem->initial_point();

  UntangleResult result;
  result.before = result.after = problem->check(x.data());
  result.stuck_cells = problem->stuck_cells();
  result.free_nodes = static_cast<int>(problem->total_free_nodes());
  result.method = to_string(options.method);
  Summary& s = result.summary;
  auto finish = [&](Status status, std::string reason) {
    s.optimizer = "untangle-" + result.method;
    s.status = status;
    s.reason = std::move(reason);
    s.initial.tangled = result.before.tangled_cells;
    s.final.tangled = result.after.tangled_cells;
    s.evaluations = s.gradient_evaluations = problem->evaluations();
    s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    s.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    return result;
  };
  if (result.before.tangled_cells == 0) return finish(Status::kConverged, "no tangled element");
  if (problem->stuck_cells() > 0)
    return finish(Status::kFailed, std::to_string(problem->stuck_cells()) +
                                       " tangled elements have a corner with no free node (the boundary or fixed nodes "
                                       "would have to move)");

  UntangleRun run(*problem, options, x);
  Status status = Status::kFailed;
  for (std::size_t i = 0; i < methods.size() && status != Status::kConverged; ++i) {
    if (i > 0) x = run.best();
    Summary stage = methods[i] == UntangleMethod::kKnupp ? run_knupp(run, x, settings[i])
                                                          : run_regularized(run, x, settings[i]);
    result.method = stage.optimizer;
    status = stage.status;
    result.stages.push_back(std::move(stage));
    if (status != Status::kConverged && status != Status::kFailed) break;
  }
  if (status != Status::kConverged) x = run.best();
  mesh.points = problem->points_at(x.data());
  result.after = problem->check(x.data());
  // The best iterate a method passed through may be untangled though the method itself gave up
  // later: untangled is untangled.
  if (status == Status::kFailed && result.after.tangled_cells == 0) status = Status::kConverged;
  s.iterations = run.iterations();
  const std::string left = std::to_string(result.after.tangled_cells) + " tangled elements left";
  switch (status) {
    case Status::kConverged: return finish(status, "no tangled element left");
    case Status::kFailed:
      return finish(status, left + " where the untangling objectives stop decreasing (with " +
                                   (options.surface ? std::string("the boundary sliding") : std::string("the boundary fixed")) +
                                   " there may be no untangled placement)");
    case Status::kIterationLimit: return finish(status, "iteration limit reached with " + left);
    case Status::kTimeLimit: return finish(status, "time limit reached with " + left);
    case Status::kInterrupted: return finish(status, "interrupted with " + left);
    default: return finish(status, left);
  }
}

template UntangleResult untangle(mesh::CellMesh<8>&, const UntangleOptions&);
template UntangleResult untangle(mesh::CellMesh<4>&, const UntangleOptions&);

nlohmann::json to_json(const UntangleResult& r) {
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages)
    stages.push_back({{"method", s.optimizer},
                      {"status", stage_outcome(s)},
                      {"iterations", s.iterations},
                      {"evaluations", s.evaluations},
                      {"seconds", s.wall_seconds},
                      {"tangled_after", s.final.tangled}});
  return {{"status", outcome(r)},
          {"success", r.success()},
          {"method", r.method},
          {"reason", r.summary.reason},
          {"tangled", {{"before", r.before.tangled_cells}, {"after", r.after.tangled_cells}}},
          {"negative_corners", {{"before", r.before.negative_corners}, {"after", r.after.negative_corners}}},
          {"min_determinant", {{"before", number(r.before.min_determinant)}, {"after", number(r.after.min_determinant)}}},
          {"stuck_cells", r.stuck_cells},
          {"free_nodes", r.free_nodes},
          {"iterations", r.summary.iterations},
          {"evaluations", r.summary.evaluations},
          {"seconds", r.summary.wall_seconds},
          {"stages", stages}};
}

}  // namespace hexshape::optimizers
