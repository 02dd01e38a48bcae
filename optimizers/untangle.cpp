#include "optimizers/untangle.hpp"

#include "mesh/error.hpp"
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/minimizer.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/untangle_stages.hpp"

#include <cmath>
#include <cstdio>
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

UntangleStage StageRecorder::finish(UntangleStatus status, const CornerCheck& check) const {
  UntangleStage stage;
  stage.method = method_;
  stage.status = status;
  stage.iterations = run_.iterations() - iterations0_;
  stage.evaluations = run_.problem().evaluations() - evaluations0_;
  stage.seconds = run_.elapsed() - start_;
  stage.tangled_after = check.tangled_cells;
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

std::optional<UntangleStatus> UntangleRun::limit() const {
  if (options_.interrupt && options_.interrupt->load(std::memory_order_relaxed)) return UntangleStatus::kInterrupted;
  if (elapsed() > options_.time_limit) return UntangleStatus::kTimeLimit;
  if (iterations_ >= options_.max_iterations) return UntangleStatus::kIterationLimit;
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

std::string to_string(UntangleStatus s) {
  switch (s) {
    case UntangleStatus::kUntangled: return "untangled";
    case UntangleStatus::kAlreadyUntangled: return "already-untangled";
    case UntangleStatus::kImpossible: return "impossible";
    case UntangleStatus::kStalled: return "stalled";
    case UntangleStatus::kIterationLimit: return "iteration-limit";
    case UntangleStatus::kTimeLimit: return "time-limit";
    case UntangleStatus::kInterrupted: return "interrupted";
  }
  return "unknown";
}

template <int K>
UntangleResult untangle(mesh::CellMesh<K>& mesh, const UntangleOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  // Every method's settings are checked before anything runs, so a typo is an error even on a
  // mesh that needs no untangling.
  std::vector<UntangleMethod> methods;
  if (options.method == UntangleMethod::kAuto) methods = {UntangleMethod::kRegularized, UntangleMethod::kKnupp};
  else methods = {options.method};
  std::vector<nlohmann::json> settings;
  for (UntangleMethod m : methods) settings.push_back(settings_for(options, m));

  std::unique_ptr<UntangleProblem> problem = make_untangle_problem(mesh, options.threads);
  Eigen::VectorXd x = problem->initial_point();
  const CornerCheck initial = problem->check(x.data());

  UntangleResult result;
  result.initial_tangled = result.final_tangled = initial.tangled_cells;
  result.initial_negative_corners = result.final_negative_corners = initial.negative_corners;
  result.initial_min_determinant = result.final_min_determinant = initial.min_determinant;
  result.stuck_cells = problem->stuck_cells();
  result.free_nodes = problem->num_free_nodes();
  result.method = to_string(options.method);
  if (initial.tangled_cells == 0) {
    result.status = UntangleStatus::kAlreadyUntangled;
    result.reason = "no tangled element";
    result.wall_seconds = seconds();
    return result;
  }
  if (problem->stuck_cells() > 0) {
    result.status = UntangleStatus::kImpossible;
    result.reason = std::to_string(problem->stuck_cells()) +
                    " tangled elements have a corner with no free node (the boundary or fixed nodes would have to move)";
    result.wall_seconds = seconds();
    return result;
  }

  UntangleRun run(*problem, options, x);
  bool untangled = false;
  for (std::size_t i = 0; i < methods.size() && !untangled; ++i) {
    if (i > 0) x = run.best();
    const UntangleStage stage = methods[i] == UntangleMethod::kKnupp ? run_knupp(run, x, settings[i])
                                                                       : run_regularized(run, x, settings[i]);
    result.stages.push_back(stage);
    result.method = stage.method;
    result.status = stage.status;
    untangled = stage.status == UntangleStatus::kUntangled;
    if (!untangled && stage.status != UntangleStatus::kStalled) break;
  }
  if (!untangled) x = run.best();
  mesh.points = problem->points_at(x.data());
  const CornerCheck final = problem->check(x.data());
  result.final_tangled = final.tangled_cells;
  result.final_negative_corners = final.negative_corners;
  result.final_min_determinant = final.min_determinant;
  result.iterations = run.iterations();
  result.evaluations = problem->evaluations();
  result.wall_seconds = seconds();
  switch (result.status) {
    case UntangleStatus::kUntangled: result.reason = "no tangled element left"; break;
    case UntangleStatus::kStalled:
      result.reason = std::to_string(final.tangled_cells) +
                      " tangled elements left where the untangling objectives stop decreasing (with the boundary fixed "
                      "there may be no untangled placement)";
      break;
    case UntangleStatus::kIterationLimit:
      result.reason = "iteration limit reached with " + std::to_string(final.tangled_cells) + " tangled elements left";
      break;
    case UntangleStatus::kTimeLimit:
      result.reason = "time limit reached with " + std::to_string(final.tangled_cells) + " tangled elements left";
      break;
    case UntangleStatus::kInterrupted:
      result.reason = "interrupted with " + std::to_string(final.tangled_cells) + " tangled elements left";
      break;
    default: break;
  }
  return result;
}

template UntangleResult untangle(mesh::CellMesh<8>&, const UntangleOptions&);
template UntangleResult untangle(mesh::CellMesh<4>&, const UntangleOptions&);

nlohmann::json to_json(const UntangleResult& r) {
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages)
    stages.push_back({{"method", s.method},
                      {"status", to_string(s.status)},
                      {"iterations", s.iterations},
                      {"evaluations", s.evaluations},
                      {"seconds", s.seconds},
                      {"tangled_after", s.tangled_after}});
  return {{"status", to_string(r.status)},
          {"success", r.success()},
          {"method", r.method},
          {"reason", r.reason},
          {"tangled", {{"before", r.initial_tangled}, {"after", r.final_tangled}}},
          {"negative_corners", {{"before", r.initial_negative_corners}, {"after", r.final_negative_corners}}},
          {"min_determinant", {{"before", number(r.initial_min_determinant)}, {"after", number(r.final_min_determinant)}}},
          {"stuck_cells", r.stuck_cells},
          {"free_nodes", r.free_nodes},
          {"iterations", r.iterations},
          {"evaluations", r.evaluations},
          {"seconds", r.wall_seconds},
          {"stages", stages}};
}

}  // namespace hexshape::optimizers
