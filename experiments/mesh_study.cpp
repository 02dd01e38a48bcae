#include "experiments/mesh_study.hpp"

#include "experiments/file_name.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <sstream>

namespace hexshape::experiments {
namespace {

const std::vector<std::string> kAxes = {"mesh", "optimizer", "boundary", "metric"};

std::vector<std::string> string_list(ObjectReader& top, const std::string& key, const std::vector<std::string>& allowed) {
  const Json* v = top.take(key);
  if (!v || !v->is_array() || v->empty()) top.fail(key, "expected a non-empty array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    const Json& s = (*v)[i];
    const std::string where = index_path(top.path_of(key), static_cast<int>(i));
    if (!s.is_string()) ErrorNamer().fail(where, "expected a string");
    const std::string text = s.get<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), text) == allowed.end()) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      ErrorNamer().fail(where, "expected one of " + known + ", got \"" + text + "\"");
    }
    if (std::find(out.begin(), out.end(), text) != out.end()) ErrorNamer().fail(where, "\"" + text + "\" is listed twice");
    out.push_back(text);
  }
  return out;
}

MeshSource file_source(const Json& file, const std::string& where, const std::filesystem::path& base_dir) {
  const Json mesh = {{"file", file}, {"kind", "hex"}};
  ObjectReader r(mesh, where, ErrorNamer());
  MeshSource s = read_mesh_source(r, base_dir);
  r.finish();
  return s;
}

// A "run" object: the preset, problem and stop of an optimize spec, problem.boundary excepted.
Json read_run_object(const Json& value, const std::string& where) {
  ObjectReader r(value, where, ErrorNamer());
  Json out = Json::object();
  for (const char* key : {"preset", "problem", "stop"})
    if (const Json* v = r.take(key)) out[key] = *v;
  r.finish();
  if (out.contains("problem") && out["problem"].is_object() && out["problem"].contains("boundary"))
    ErrorNamer().fail(where + ".problem.boundary", "set by the study's \"boundary\" list, not here");
  return out;
}

StudyMesh read_study_mesh(const Json& value, const std::string& where, const std::filesystem::path& base_dir) {
  ObjectReader r(value, where, ErrorNamer());
  StudyMesh m;
  m.label = check_plain_name(r.required_string("label"), r.path_of("label"));
  if (!r.has("file")) r.fail("file", "missing (the mesh file)");
  m.source = file_source(*r.take("file"), where, base_dir);
  if (r.has("published")) {
    const Json* p = r.take("published");
    ObjectReader pr(*p, r.path_of("published"), ErrorNamer());
    if (!pr.has("file")) pr.fail("file", "missing (the published mesh file)");
    m.published = file_source(*pr.take("file"), pr.path(), base_dir);
    m.published_by = pr.required_string("by");
    pr.finish();
  }
  if (const Json* run = r.take("run")) m.run = read_run_object(*run, r.path_of("run"));
  r.finish();
  return m;
}

std::string optimizer_name(const Json& entry) {
  if (entry.is_string()) return entry.get<std::string>();
  if (entry.is_object() && entry.contains("name") && entry["name"].is_string()) return entry["name"].get<std::string>();
  return "";
}

struct SkipRule {
  Json match;  // axis -> value
  std::string reason;
};

std::vector<SkipRule> read_skips(ObjectReader& top) {
  std::vector<SkipRule> rules;
  const Json* v = top.take("skip");
  if (!v) return rules;
  if (!v->is_array()) top.fail("skip", "expected an array of {\"optimizer\"|\"mesh\"|\"boundary\"|\"metric\": ..., \"reason\": ...}");
  for (std::size_t i = 0; i < v->size(); ++i) {
    const std::string where = index_path("skip", static_cast<int>(i));
    ObjectReader r((*v)[i], where, ErrorNamer());
    SkipRule rule;
    for (const auto& axis : kAxes)
      if (r.has(axis)) rule.match[axis] = r.required_string(axis);
    if (rule.match.empty()) r.fail("reason", "a skip rule needs at least one of mesh, optimizer, boundary, metric");
    rule.reason = r.required_string("reason");
    r.finish();
    rules.push_back(std::move(rule));
  }
  return rules;
}

const SkipRule* matching_skip(const std::vector<SkipRule>& rules, const Json& combination) {
  for (const auto& rule : rules) {
    bool all = true;
    for (const auto& [axis, value] : rule.match.items()) all = all && combination[axis] == value;
    if (all) return &rule;
  }
  return nullptr;
}

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json figures(const metrics::QualitySummary& q) {
  return {{"cells", q.cells},
          {"tangled", q.tangled},
          {"min_scaled_jacobian", number_or_null(q.scaled_jacobian.min)},
          {"worst_condition", q.condition.count > 0 ? number_or_null(q.condition.max) : Json(nullptr)},
          {"mean_condition", q.condition.count > 0 ? number_or_null(q.condition.mean) : Json(nullptr)}};
}

std::vector<double> scaled_jacobians(const std::vector<metrics::ElementQuality>& q) {
  std::vector<double> sj(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) sj[i] = q[i].scaled_jacobian;
  return sj;
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

mesh::HexMesh read_hex(const MeshSource& source) { return std::get<mesh::HexMesh>(build_mesh(source).mesh); }

std::string csv_text(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
  }
  if (v.is_number_float()) {
    char text[40];
    std::snprintf(text, sizeof text, "%.10g", v.get<double>());
    return text;
  }
  return v.dump();
}

std::string summary_csv(const Json& result) {
  std::ostringstream out;
  out << "mesh,method,boundary,metric,outcome,status,tangled,min_scaled_jacobian,worst_condition,mean_condition,"
         "deviation_max,deviation_mean,wall_seconds,cpu_seconds,iterations,evaluations,no_harm_kept\n";
  auto row = [&](const Json& mesh, const std::string& method, const Json& r, const Json& fig, const Json& dev) {
    const Json none;
    out << csv_text(mesh) << ',' << csv_text(method) << ',' << csv_text(r.value("boundary", none)) << ','
        << csv_text(r.value("metric", none)) << ',' << csv_text(r.value("outcome", none)) << ','
        << csv_text(r.value("status", none)) << ',';
    for (const char* k : {"tangled", "min_scaled_jacobian", "worst_condition", "mean_condition"})
      out << (fig.is_object() ? csv_text(fig.value(k, none)) : "") << ',';
    for (const char* k : {"max", "mean"}) out << (dev.is_object() ? csv_text(dev.value(k, none)) : "") << ',';
    for (const char* k : {"wall_seconds", "cpu_seconds", "iterations", "evaluations", "no_harm_kept"})
      out << csv_text(r.value(k, none)) << (std::string(k) == "no_harm_kept" ? "\n" : ",");
  };
  for (const Json& m : result["meshes"]) {
    row(m["label"], "input", Json::object(), m["input"], Json());
    if (m["published"].is_object())
      row(m["label"], "published: " + m["published"]["by"].get<std::string>(), Json::object(), m["published"]["figures"],
          m["published"]["deviation"]);
  }
  for (const Json& r : result["runs"]) row(r["mesh"], r["optimizer"].get<std::string>(), r, r["after"], r["deviation"]);
  return out.str();
}

void write_cells_csv(const std::filesystem::path& path, const std::vector<std::pair<std::string, std::vector<double>>>& columns) {
  std::ostringstream out;
  out << "cell";
  for (const auto& [name, values] : columns) out << ',' << name;
  out << '\n';
  const std::size_t n = columns.empty() ? 0 : columns.front().second.size();
  char text[32];
  for (std::size_t c = 0; c < n; ++c) {
    out << c;
    for (const auto& [name, values] : columns) {
      std::snprintf(text, sizeof text, ",%.9g", values[c]);
      out << text;
    }
    out << '\n';
  }
  mesh::write_file_atomically(path, out.str());
}

// Runs one combination on `m` (a copy of the input); `node_distance` gets the result's per-node
// boundary distance.
optimizers::OptimizeRequest run_request(const StudyRun& study_run, const RunContext& context) {
  optimizers::OptimizeRequest request = study_run.run.request;
  if (request.problem.threads == 0) request.problem.threads = context.threads;
  request.options.interrupt = context.interrupt;
  request.options.progress = !context.quiet;
  return request;
}

// The untangled start every run of one mesh and boundary mode shares (optimizers::untangle_start
// with the first such run's request: untangling reads only the boundary mode, the feature angle,
// the untangling settings, threads and limits, which the runs of a mesh share).
struct SharedStart {
  std::shared_ptr<const optimizers::UntangledStart> start;
  Json record;
};

SharedStart shared_start(const StudyRun& study_run, const mesh::HexMesh& input, const RunContext& context) {
  optimizers::OptimizeRequest request = run_request(study_run, context);
  const auto wall_start = std::chrono::steady_clock::now();
  SharedStart shared;
  shared.start = std::make_shared<const optimizers::UntangledStart>(optimizers::untangle_start(input, request));
  const optimizers::UntangledStart& s = *shared.start;
  shared.record = {{"boundary", study_run.boundary},
                   {"ran", s.untangle.has_value()},
                   {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count()},
                   {"cpu_seconds", s.cpu_seconds}};
  if (s.untangle) {
    shared.record["status"] = optimizers::outcome(*s.untangle);
    shared.record["tangled"] = {{"before", s.untangle->before.tangled_cells}, {"after", s.untangle->after.tangled_cells}};
    shared.record["iterations"] = s.untangle->summary.iterations;
    shared.record["evaluations"] = s.untangle->summary.evaluations;
  }
  if (s.surface) shared.record["released_nodes"] = s.surface->count(boundary::NodeKind::kReleased);
  return shared;
}

Json run_one(const StudyRun& study_run, const std::shared_ptr<const optimizers::UntangledStart>& start,
             const mesh::HexMesh& input, const RunContext& context, mesh::HexMesh& m, std::vector<double>& node_distance) {
  const RunSpec& run = study_run.run;
  Json rec = {{"optimizer", study_run.optimizer}, {"boundary", study_run.boundary}, {"metric", study_run.metric},
              {"label", run.label}, {"spec", run.resolved}};
  optimizers::OptimizeRequest request = run_request(study_run, context);
  request.start = start;
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = cpu_seconds();
  try {
    const optimizers::OptimizeResult r = optimizers::optimize(m, request);
    rec["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    rec["cpu_seconds"] = cpu_seconds() - cpu_start;
    rec["outcome"] = r.interrupted() ? "interrupted" : r.untangle_failed() ? "cannot untangle" : "optimized";
    rec["status"] = optimizers::to_string(r.summary.status);
    rec["reason"] = r.summary.reason;
    rec["iterations"] = r.summary.iterations + (r.untangle && r.shape_stage ? r.untangle->summary.iterations : 0);
    rec["evaluations"] = r.summary.evaluations + (r.untangle && r.shape_stage ? r.untangle->summary.evaluations : 0);
    // The untangling is the mesh's shared start (its "untangled" record), not part of this run's time.
    rec["untangle_seconds"] = r.untangle ? Json(r.untangle->summary.wall_seconds) : Json(nullptr);
    rec["untangle_shared"] = r.untangle.has_value();
    rec["before"] = figures(r.before);
    rec["after"] = figures(r.after);
    rec["no_harm_kept"] = r.no_harm ? Json(r.no_harm->t) : Json(nullptr);
    const boundary::SurfaceDeviation d = r.boundary ? r.boundary->deviation : boundary::surface_deviation(input, m);
    rec["deviation"] = optimizers::to_json(d);
    node_distance = d.node_distance;
    if (r.boundary)
      rec["surface"] = {{"patches", r.boundary->patches}, {"curves", r.boundary->curves}, {"corners", r.boundary->corners},
                        {"sliding_nodes", r.boundary->sliding_nodes}, {"released_nodes", r.boundary->released_nodes}};
  } catch (const std::exception& e) {
    rec["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    rec["cpu_seconds"] = cpu_seconds() - cpu_start;
    rec["outcome"] = "error";
    rec["status"] = "error";
    rec["reason"] = e.what();
    rec["after"] = nullptr;
    rec["deviation"] = nullptr;
  }
  return rec;
}

}  // namespace

MeshStudySpec parse_mesh_study(const Json& raw, const std::filesystem::path& base_dir, const std::string& name) {
  MeshStudySpec s;
  s.name = name;
  ObjectReader top(raw, "", ErrorNamer());
  top.string("name", name);
  top.string("description", "");
  top.string("type", "mesh-study");
  const Json* meshes = top.take("meshes");
  if (!meshes || !meshes->is_array() || meshes->empty()) top.fail("meshes", "expected a non-empty array of {\"label\", \"file\"}");
  for (std::size_t i = 0; i < meshes->size(); ++i) {
    StudyMesh m = read_study_mesh((*meshes)[i], index_path("meshes", static_cast<int>(i)), base_dir);
    for (const auto& other : s.meshes)
      if (other.label == m.label) ErrorNamer().fail(index_path("meshes", static_cast<int>(i)) + ".label", "\"" + m.label + "\" is used twice");
    s.meshes.push_back(std::move(m));
  }
  const Json* optimizers_list = top.take("optimizers");
  if (!optimizers_list || !optimizers_list->is_array() || optimizers_list->empty())
    top.fail("optimizers", "expected a non-empty array of optimizer names or {\"name\", \"settings\"}");
  const std::vector<std::string> boundaries = string_list(top, "boundary", {"fixed", "slide"});
  const std::vector<std::string> metric_list = string_list(top, "metrics", {});
  const std::vector<SkipRule> skips = read_skips(top);
  Json base = Json::object();
  if (const Json* run = top.take("run")) base = read_run_object(*run, "run");
  top.object("outputs", [&](ObjectReader& r) {
    s.write_meshes = r.boolean("meshes", false);
    s.write_cells = r.boolean("cells", true);
    s.format = r.choice("format", "vtu", {"vtu", "vtk"});
  });
  top.finish();

  for (std::size_t mi = 0; mi < s.meshes.size(); ++mi) {
    for (std::size_t oi = 0; oi < optimizers_list->size(); ++oi) {
      const Json& opt = (*optimizers_list)[oi];
      const std::string opt_name = optimizer_name(opt);
      if (opt_name.empty())
        ErrorNamer().fail(index_path("optimizers", static_cast<int>(oi)), "expected an optimizer name or {\"name\", \"settings\"}");
      for (const auto& b : boundaries)
        for (const auto& metric : metric_list) {
          const Json combination = {{"mesh", s.meshes[mi].label}, {"optimizer", opt_name}, {"boundary", b}, {"metric", metric}};
          if (const SkipRule* rule = matching_skip(skips, combination)) {
            Json skipped = combination;
            skipped["reason"] = rule->reason;
            s.skipped.push_back(std::move(skipped));
            continue;
          }
          Json point = base;
          merge_patch(point, s.meshes[mi].run);
          point["name"] = name;
          point["label"] = opt_name + " / " + b + " / " + metric;
          point["mesh"] = {{"file", s.meshes[mi].source.file}, {"kind", "hex"}};
          point["metric"] = metric;
          point["optimizer"] = opt;
          point["problem"]["boundary"] = b;
          StudyRun run;
          run.mesh = static_cast<int>(mi);
          run.optimizer = opt_name;
          run.boundary = b;
          run.metric = metric;
          try {
            ExperimentSpec one = parse_experiment(point, base_dir, name);
            run.run = std::move(one.runs.at(0));
          } catch (const InputError& e) {
            // The run's keys come from "run", "optimizers[i]" and "metrics": say which combination.
            throw InputError("mesh-study (" + s.meshes[mi].label + ", " + opt_name + ", " + b + ", " + metric + "): " +
                             e.what() + " (in \"run\", meshes[" + std::to_string(mi) + "].run, \"optimizers\" or \"metrics\")");
          }
          s.runs.push_back(std::move(run));
        }
    }
  }
  if (s.runs.empty()) ErrorNamer().fail("skip", "every combination is skipped: nothing would run");
  return s;
}

Json run_mesh_study(const MeshStudySpec& spec, const RunContext& context) {
  Json result = {{"name", spec.name}, {"status", "running"}, {"meshes", Json::array()}, {"runs", Json::array()},
                 {"skipped", spec.skipped}, {"files", Json::array()}};
  if (!context.out_dir.empty()) std::filesystem::create_directories(context.out_dir);
  const int total = static_cast<int>(spec.runs.size());
  int index = 0;
  bool interrupted = false;
  auto checkpoint = [&] {
    if (!context.out_dir.empty()) {
      mesh::write_file_atomically(context.out_dir / "summary.csv", summary_csv(result));
      bool listed = false;
      for (const auto& f : result["files"]) listed = listed || f == "summary.csv";
      if (!listed) result["files"].push_back("summary.csv");
    }
    if (context.checkpoint) context.checkpoint(result);
  };
  for (int mi = 0; mi < static_cast<int>(spec.meshes.size()) && !interrupted; ++mi) {
    const StudyMesh& sm = spec.meshes[mi];
    const mesh::HexMesh input = read_hex(sm.source);
    const std::vector<metrics::ElementQuality> q_in = metrics::cell_qualities(input);
    std::vector<std::pair<std::string, std::vector<double>>> columns{{"input", scaled_jacobians(q_in)}};
    Json mrec = {{"label", sm.label}, {"file", sm.source.file}, {"cells", input.num_cells()},
                 {"nodes", metrics::summarize(input).nodes}, {"input", figures(metrics::summarize(input))},
                 {"published", nullptr}};
    if (sm.published) {
      const mesh::HexMesh published = read_hex(*sm.published);
      const std::vector<metrics::ElementQuality> q_pub = metrics::cell_qualities(published);
      const bool same_cells = published.cells == input.cells;
      mrec["published"] = {{"file", sm.published->file},
                           {"by", sm.published_by},
                           {"same_cells", same_cells},
                           {"figures", figures(metrics::summarize(published))},
                           {"deviation", optimizers::to_json(boundary::surface_deviation(input, published))}};
      if (same_cells) columns.emplace_back("published", scaled_jacobians(q_pub));
    }
    mrec["untangled"] = Json::array();
    result["meshes"].push_back(mrec);
    checkpoint();
    std::map<std::string, std::shared_ptr<const optimizers::UntangledStart>> starts;  // by boundary mode
    for (const StudyRun& run : spec.runs) {
      if (run.mesh != mi) continue;
      if (!starts.count(run.boundary) && !(context.interrupt && context.interrupt->load())) {
        if (!context.quiet) std::fprintf(stderr, "%s: the untangled start with boundary %s\n", sm.label.c_str(), run.boundary.c_str());
        try {
          SharedStart shared = shared_start(run, input, context);
          starts[run.boundary] = shared.start;
          result["meshes"][mi]["untangled"].push_back(std::move(shared.record));
        } catch (const std::exception& e) {
          // Each run then fails alone with this message (run_one untangles nothing itself).
          starts[run.boundary] = nullptr;
          result["meshes"][mi]["untangled"].push_back({{"boundary", run.boundary}, {"error", e.what()}});
        }
      }
      if (context.interrupt && context.interrupt->load()) {
        interrupted = true;
        break;
      }
      char id[16];
      std::snprintf(id, sizeof id, "%03d", index);
      if (!context.quiet)
        std::fprintf(stderr, "[%d/%d] %s: %s\n", index + 1, total, sm.label.c_str(), run.run.label.c_str());
      mesh::HexMesh m = input;
      std::vector<double> node_distance;
      Json rec;
      if (!starts[run.boundary]) {
        rec = {{"optimizer", run.optimizer}, {"boundary", run.boundary}, {"metric", run.metric}, {"label", run.run.label},
               {"spec", run.run.resolved}, {"wall_seconds", 0.0}, {"cpu_seconds", 0.0}, {"after", nullptr},
               {"deviation", nullptr}};
        const bool stopped = context.interrupt && context.interrupt->load();
        rec["outcome"] = rec["status"] = stopped ? "interrupted" : "error";
        rec["reason"] = stopped ? "interrupted" : "the untangled start could not be made (see the mesh's \"untangled\")";
      } else {
        rec = run_one(run, starts[run.boundary], input, context, m, node_distance);
      }
      rec["id"] = id;
      rec["mesh"] = sm.label;
      rec["files"] = Json::array();
      if (rec["outcome"] == "interrupted") interrupted = true;
      if (rec["outcome"] != "error") {
        const std::vector<metrics::ElementQuality> q = metrics::cell_qualities(m);
        columns.emplace_back(run.optimizer + "/" + run.boundary + "/" + run.metric, scaled_jacobians(q));
        if (spec.write_meshes && !context.out_dir.empty()) {
          const std::string file = "mesh-" + std::string(id) + "." + spec.format;
          mesh::WriteOptions write;
          write.cell_fields = metrics::quality_fields(q);
          if (static_cast<int>(node_distance.size()) == m.num_points())
            write.point_fields.push_back({"boundary_distance", node_distance, 1});
          mesh::write_mesh(file_in(context.out_dir, file, "name"), m, write);
          rec["files"].push_back(file);
        }
      }
      if (!context.quiet) {
        const Json& a = rec["after"];
        std::fprintf(stderr, "[%d/%d] %s: %s, %s; %.2f s\n", index + 1, total, sm.label.c_str(),
                     rec["outcome"].get<std::string>().c_str(),
                     a.is_object() ? ("tangled " + a["tangled"].dump() + ", min SJ " + a["min_scaled_jacobian"].dump() +
                                      ", worst " + a["worst_condition"].dump()).c_str()
                                   : rec["reason"].get<std::string>().c_str(),
                     rec["wall_seconds"].get<double>());
      }
      result["runs"].push_back(std::move(rec));
      ++index;
      checkpoint();
      if (interrupted) break;
    }
    if (spec.write_cells && !context.out_dir.empty()) {
      const std::string file = "cells-" + sm.label + ".csv";
      write_cells_csv(file_in(context.out_dir, file, "meshes[].label"), columns);
      result["meshes"][mi]["cells_file"] = file;
      result["files"].push_back(file);
    }
  }
  result["status"] = interrupted ? "interrupted" : "complete";
  if (interrupted) result["interrupted"] = true;
  checkpoint();
  return result;
}

}  // namespace hexshape::experiments
