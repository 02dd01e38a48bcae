#include "experiments/spec.hpp"

#include "experiments/experiment_types.hpp"
#include "experiments/file_name.hpp"
#include "experiments/sweep.hpp"
#include "metrics/registry.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"

#include <fstream>
#include <sstream>

namespace hexshape::experiments {
namespace {

const std::set<std::string> kTopLevel = {"name",      "description", "type", "label", "preset",      "mesh",   "metric",
                                         "optimizer", "problem",     "stop", "sweep", "repetitions", "outputs"};

std::string known_list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Floor, culling and gradient start from the preset; a key given (not null) overrides it.
void read_problem(ObjectReader& r, optimizers::OptimizeRequest& request) {
  optimizers::ProblemOptions& o = request.problem;
  // A removed option is named as such, so an old experiment file does not just read "unknown key".
  if (r.has("free_nodes"))
    r.fail("free_nodes", "no longer an option: after culling, the free nodes are the non-boundary nodes of the "
                         "elements whose condition is >= p, and every element touching one is in the objective");
  o.p = r.number("p", 2.0, 1.0, 1e6);
  if (const auto floor = r.optional_number("floor", 0.0, std::numeric_limits<double>::infinity())) o.floor = floor;
  o.cull = r.boolean("cull", o.cull);
  o.measure = optimizers::parse_element_measure(r.choice("measure", "worst", {"worst", "rms"}));
  o.gradient = optimizers::parse_gradient_mode(r.choice("gradient", optimizers::to_string(o.gradient), {"analytic", "numerical"}));
  o.fd_step = r.number("fd_step", 1e-6, 1e-12, 0.1);
  o.threads = static_cast<int>(r.integer("threads", 0, 0, 4096));
  request.boundary = optimizers::parse_boundary_mode(r.choice("boundary", "fixed", {"fixed", "slide"}));
  o.target_matrix = metrics::parse_target_kind(r.choice("target", "ideal", {"ideal", "initial"}));
  request.feature_angle = r.number("feature_angle", 35.0, 1.0, 179.0);
  request.surface_tolerance = r.number("surface_tolerance", request.surface_tolerance, 0.0, 0.1);
  request.max_boundary_displacement = r.number("max_boundary_displacement", request.max_boundary_displacement, 0.0, 1.0);
  if (const auto bound = r.optional_number("max_surface_deviation", 0.0, 1.0)) request.max_surface_deviation = *bound;
  request.do_no_harm = r.boolean("do_no_harm", request.do_no_harm);
}

void read_stop(ObjectReader& r, optimizers::OptimizerOptions& o) {
  o.time_limit = r.number("time_limit", std::numeric_limits<double>::infinity(), 1e-6, 1e9);
  o.max_iterations = static_cast<int>(r.integer("max_iterations", 100000, 0, 1'000'000'000));
  o.max_evaluations = r.integer("max_evaluations", 0, 0, std::numeric_limits<long>::max());
  o.stop_at_target = r.boolean("at_target", true);
  o.gradient_tolerance = r.number("gradient_tolerance", 0.0, 0.0, 1e12);
  o.objective_tolerance = r.number("objective_tolerance", 0.0, 0.0, 1.0);
}

// The preset's optimizer unless "optimizer" names one; its settings are checked here, without a
// mesh, so a bad setting is reported before the first run instead of in the middle of a sweep.
void read_optimizer(ObjectReader& top, optimizers::OptimizeRequest& request, const ErrorNamer& namer) {
  const Json* v = top.take("optimizer");
  std::string where = "optimizer";
  if (!v) {
    // the preset's
  } else if (v->is_string()) {
    request.optimizer = v->get<std::string>();
  } else if (v->is_object()) {
    ObjectReader r(*v, "optimizer", namer);
    request.optimizer = r.required_string("name");
    where = "optimizer.name";
    if (const Json* s = r.take("settings")) {
      if (!s->is_object()) r.fail("settings", "expected a JSON object");
      request.options.settings = *s;
    }
    r.finish();
  } else {
    namer.fail("optimizer", "expected an optimizer name or {\"name\": ..., \"settings\": {...}}");
  }
  if (!optimizers::has_optimizer(request.optimizer)) {
    std::string known;
    for (const auto& n : optimizers::optimizer_names()) known += (known.empty() ? "" : ", ") + n + (n.back() == ':' ? "<ALGORITHM>" : "");
    namer.fail(where, "unknown optimizer '" + request.optimizer + "' (known: " + known + ")");
  }
  try {
    optimizers::make_optimizer(request.optimizer);
  } catch (const InputError& e) {
    namer.fail(where, e.what());
  }
  try {
    optimizers::validate_settings(request.optimizer, request.options.settings);
  } catch (const InputError& e) {
    // validate_settings names the key under "settings" ("settings.armijo: ..."); the JSON path
    // of that object is optimizer.settings.
    throw InputError(namer.name("optimizer") + "." + e.what());
  }
}

// The preset every point starts from: optimizer, floor, culling and gradient.
void read_preset(ObjectReader& top, optimizers::OptimizeRequest& request) {
  const std::string name = top.string("preset", kDefaultPreset);
  const auto preset = optimizers::presets().find(name);
  if (!preset) {
    const std::vector<std::string> known = optimizers::presets().names();
    const std::string hint = suggestion(name, {known.begin(), known.end()});
    top.fail("preset", "unknown preset '" + name + "'" + (hint.empty() ? "" : " (" + hint + ")") + " (known: " +
                           known_list(known) + ")");
  }
  optimizers::apply(preset->value, request);
}

RunSpec read_run(const Json& point, const std::string& experiment_name, const ErrorNamer& namer,
                 const std::filesystem::path& base_dir) {
  RunSpec run;
  run.resolved = point;
  ObjectReader top(point, "", namer);
  if (top.string("name", experiment_name) != experiment_name)
    top.fail("name", "a sweep point cannot rename the experiment (its runs share one output folder)");
  top.string("description", "");
  top.choice("type", "optimize", {"optimize"});
  run.label = top.string("label", "");
  if (!top.has("mesh")) {
    top.take("mesh");
    top.fail("mesh", "missing (expected {\"generator\": \"box\", ...} or {\"file\": ...})");
  }
  top.object("mesh", [&](ObjectReader& r) { run.mesh = read_mesh_source(r, base_dir); });
  run.request.metric = top.string("metric", "condition");
  if (!metrics::has_metric(run.request.metric))
    top.fail("metric", "unknown metric '" + run.request.metric + "' (known: " + known_list(metrics::metric_names()) + ")");
  read_preset(top, run.request);
  read_optimizer(top, run.request, namer);
  top.object("problem", [&](ObjectReader& r) { read_problem(r, run.request); });
  top.object("stop", [&](ObjectReader& r) { read_stop(r, run.request.options); });
  top.finish();
  return run;
}

Outputs read_outputs(ObjectReader& top) {
  Outputs o;
  top.object("outputs", [&](ObjectReader& r) {
    o.summary = r.boolean("summary", true);
    o.trace = r.boolean("trace", true);
    o.meshes = r.choice("meshes", "none", {"none", "final", "initial-and-final"});
    o.format = r.choice("format", "vtu", {"vtu", "vtk"});
  });
  return o;
}

struct Repetitions {
  std::vector<std::uint64_t> seeds;  // empty: one run per point, no seed override
  std::vector<PathStep> seed_path;
  std::string seed_path_text;
};

Repetitions read_repetitions(ObjectReader& top) {
  Repetitions reps;
  const Json* v = top.take("repetitions");
  if (!v) return reps;
  ErrorNamer plain;
  long long count = 0, first = 1;
  if (v->is_number_integer()) {
    count = v->get<long long>();
    if (count < 1 || count > 100000) plain.fail("repetitions", "expected an integer in [1, 100000] or an object");
    reps.seed_path_text = "mesh.perturb.seed";
  } else {
    ObjectReader r(*v, "repetitions", plain);
    reps.seed_path_text = r.string("seed_path", "mesh.perturb.seed");
    first = r.integer("first_seed", 1, 0, std::numeric_limits<long long>::max() / 2);
    if (const Json* seeds = r.take("seeds")) {
      if (!seeds->is_array() || seeds->empty()) r.fail("seeds", "expected a non-empty array of integers >= 0");
      for (std::size_t i = 0; i < seeds->size(); ++i) {
        const Json& s = (*seeds)[i];
        if (!s.is_number_integer() || s.get<long long>() < 0)
          plain.fail(index_path("repetitions.seeds", static_cast<int>(i)), "expected an integer >= 0");
        reps.seeds.push_back(s.get<std::uint64_t>());
      }
      if (r.has("count")) {
        const long long c = r.integer("count", 0, 1, 100000);
        if (c != static_cast<long long>(reps.seeds.size())) r.fail("count", "differs from the number of seeds");
      }
      if (r.has("first_seed")) r.fail("first_seed", "not used with 'seeds'");
    } else {
      count = r.integer("count", 1, 1, 100000);
    }
    r.finish();
  }
  reps.seed_path = parse_path(reps.seed_path_text, "repetitions.seed_path");
  if (reps.seeds.empty())
    for (long long i = 0; i < count; ++i) reps.seeds.push_back(static_cast<std::uint64_t>(first + i));
  return reps;
}

}  // namespace

ExperimentSpec parse_experiment(const Json& raw, const std::filesystem::path& base_dir, const std::string& name_fallback) {
  ErrorNamer plain;
  if (!raw.is_object()) plain.fail("", "an experiment spec must be a JSON object");
  ExperimentSpec spec;
  spec.raw = raw;
  spec.base_dir = base_dir;
  spec.name = name_fallback;
  if (raw.contains("name")) {
    if (!raw["name"].is_string()) plain.fail("name", "expected a string");
    spec.name = check_plain_name(raw["name"].get<std::string>(), "name");
  } else {
    check_plain_name(spec.name, "name (not set; taken from the file name)");
  }
  if (raw.contains("description")) {
    if (!raw["description"].is_string()) plain.fail("description", "expected a string");
    spec.description = raw["description"].get<std::string>();
  }
  if (raw.contains("type")) {
    if (!raw["type"].is_string()) plain.fail("type", "expected a string");
    spec.type = raw["type"].get<std::string>();
  }
  const auto type = experiment_types().find(spec.type);
  if (!type) {
    const std::vector<std::string> known = experiment_types().names();
    const std::string hint = suggestion(spec.type, {known.begin(), known.end()});
    plain.fail("type", "unknown experiment type '" + spec.type + "'" + (hint.empty() ? "" : " (" + hint + ")") +
                           " (known: " + known_list(known) + ")");
  }
  type->value.parse(spec);
  return spec;
}

void parse_optimize(ExperimentSpec& spec) {
  const Json& raw = spec.raw;
  ErrorNamer plain;
  // Unknown top-level keys first, so a typo in the base is reported once, by its own name.
  for (const auto& [key, value] : raw.items())
    if (!kTopLevel.count(key)) {
      const std::string hint = suggestion(key, kTopLevel);
      plain.fail(key, "unknown key" + (hint.empty() ? "" : " (" + hint + ")"));
    }
  ObjectReader top(raw, "", plain);
  spec.outputs = read_outputs(top);
  const Repetitions reps = read_repetitions(top);

  Json base = raw;
  base.erase("sweep");
  base.erase("repetitions");
  base.erase("outputs");
  const Json* sweep = raw.contains("sweep") ? &raw["sweep"] : nullptr;
  std::vector<SweepPoint> points = expand_sweep(base, sweep);
  spec.points = static_cast<int>(points.size());
  spec.repetitions = reps.seeds.empty() ? 1 : static_cast<int>(reps.seeds.size());

  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string prefix = sweep ? index_path("sweep", static_cast<int>(i)) : "";
    const int count = spec.repetitions;
    for (int rep = 0; rep < count; ++rep) {
      Json point = points[i].spec;
      if (!reps.seeds.empty()) {
        const Json* existing = find_at(point, reps.seed_path);
        if (reps.seed_path_text == "mesh.perturb.seed") {
          const Json* m = find_at(point, parse_path("mesh", "repetitions"));
          if (!m || !m->is_object() || m->contains("file"))
            plain.fail("repetitions", "the default seed_path mesh.perturb.seed needs a generator mesh; set 'seed_path'");
        } else if (!existing) {
          plain.fail("repetitions.seed_path", "'" + reps.seed_path_text + "' is not set in " + (prefix.empty() ? "the spec" : prefix));
        }
        set_at(point, reps.seed_path, reps.seeds[rep], "repetitions.seed_path");
      }
      const ErrorNamer namer(prefix, &base, &point);
      RunSpec run = read_run(point, spec.name, namer, spec.base_dir);
      run.point = static_cast<int>(i);
      run.repetition = rep;
      run.parameters = points[i].parameters;
      if (!reps.seeds.empty()) {
        run.seed = reps.seeds[rep];
        run.parameters[reps.seed_path_text] = reps.seeds[rep];
      }
      if (!points[i].label.empty()) run.label = points[i].label;
      spec.runs.push_back(std::move(run));
    }
  }
}

Json read_experiment_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot read the experiment file");
  std::stringstream text;
  text << in.rdbuf();
  Json raw;
  try {
    raw = Json::parse(text.str());
  } catch (const Json::parse_error& e) {
    // nlohmann reports a byte offset; turn it into a line and column.
    const std::string s = text.str();
    const std::size_t at = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, s.size());
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < at; ++i)
      if (s[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    std::string what = e.what();
    if (const auto colon = what.rfind(": "); colon != std::string::npos) what = what.substr(colon + 2);
    throw InputError(file.string() + ":" + std::to_string(line) + ":" + std::to_string(at - line_start + 1) +
                     ": not valid JSON: " + what);
  }
  return raw;
}

ExperimentSpec load_experiment(const std::filesystem::path& file) {
  ExperimentSpec spec = parse_experiment(read_experiment_json(file), file.parent_path(), file.stem().string());
  spec.source = file;
  return spec;
}

}  // namespace hexshape::experiments
