#include "reproductions/report.hpp"

#include "experiments/mesh_source.hpp"
#include "experiments/provenance.hpp"
#include "mesh/atomic_file.hpp"
#include "reproductions/embedded.hpp"
#include "reproductions/shared_meshes.hpp"
#include "reproductions/template.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

namespace hexshape::reproductions {
namespace {

using nlohmann::json;

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// Images under the output folder (plots written by plots/ scripts), relative to it.
std::vector<std::string> plots_under(const std::filesystem::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  if (dir.empty() || !std::filesystem::is_directory(dir, ec)) return found;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".svg") found.push_back(std::filesystem::relative(e.path(), dir, ec).string());
  }
  std::sort(found.begin(), found.end());
  return found;
}

json reproduction_json(const ReproductionResult& r, const std::map<std::string, std::string>& known) {
  json checks = json::array(), interpretations = json::array(), findings = json::array();
  for (const auto& c : r.checks) {
    json cj = to_json(c);
    if (known.count(c.id)) cj["known_failure"] = known.at(c.id);
    checks.push_back(cj);
  }
  for (const auto& i : r.interpretations) interpretations.push_back({{"id", i.id}, {"question", i.question}, {"reading", i.reading}});
  for (const auto& f : r.findings) findings.push_back({{"id", f.id}, {"title", f.title}, {"text", f.text}, {"data", f.data}});
  return {{"title", r.title}, {"seconds", r.seconds}, {"checks", checks}, {"findings", findings},
          {"interpretations", interpretations}, {"data", r.data}};
}

json check_value(const Check& c, const std::map<std::string, std::string>& known) {
  const bool failed = c.outcome == Outcome::kFail;
  const std::string cell = c.measured.empty()                                 ? c.note
                           : c.outcome == Outcome::kSkip && !c.note.empty() ? c.measured + " (" + c.note + ")"
                                                                              : c.measured;
  return {{"id", c.id}, {"outcome", to_string(c.outcome)}, {"known", known.count(c.id) ? json(known.at(c.id)) : json(nullptr)},
          {"known_failed", failed && known.count(c.id)}, {"cell", one_line(cell)}, {"claim", one_line(c.claim)},
          {"criterion", one_line(c.criterion)}, {"why", one_line(c.why)}, {"measured", one_line(c.measured)},
          {"note", one_line(c.note)}, {"failure", one_line(c.note.empty() ? c.measured : c.note)}};
}

// The runs of reproductions/paper/peers.json with their figures (every numeric field) as text.
json peer_values() {
  json peers = json::array();
  const json data = paper_data("peers");
  for (const auto& run : data["runs"]) {
    json figures = json::array();
    for (const auto& [key, value] : run.items())
      if (value.is_number() || (value.is_array() && !value.empty() && (value[0].is_number() || value[0].is_array())))
        figures.push_back(key + " " + value.dump());
    peers.push_back({{"id", run["id"]}, {"method", run["method"]}, {"mesh", run["mesh"]}, {"figures", figures},
                     {"source", run["source"]}, {"shown_in", run["shown_in"]}});
  }
  return peers;
}

// What reproductions/report.md reads.
json report_values(const Report& report, const ReproduceOptions& options, const std::map<std::string, std::string>& known,
                   const std::string& shared_markdown) {
  const json& j = report.json;
  const json& build = j["hexshape"];
  const json& machine = j["machine"];
  json v = {{"version", build["version"]}, {"commit", build["git_commit"].is_null() ? json("unknown") : build["git_commit"]},
            {"dirty", build["git_dirty"] == true}, {"cpu", machine["cpu_model"].is_null() ? json("unknown CPU") : machine["cpu_model"]},
            {"cores", machine["cores"]}, {"date", j["date"]}, {"mode", j["mode"]}, {"quick", options.quick},
            {"passed", report.passed}, {"failed", report.failed}, {"skipped", report.skipped}, {"seconds", report.seconds},
            {"interrupted", report.interrupted}, {"peers", peer_values()}, {"shared", shared_markdown}, {"plots", plots_under(options.out_dir)}};
  for (const std::string key : {"checks", "failures", "findings", "interpretations", "sections"}) v[key] = json::array();
  for (const auto& r : report.results) {
    for (const auto& c : r.checks) {
      v["checks"].push_back(check_value(c, known));
      if (c.outcome == Outcome::kFail) v["failures"].push_back({{"id", c.id}, {"text", v["checks"].back()["failure"]}, {"known", v["checks"].back()["known"]}});
    }
    for (const auto& f : r.findings) v["findings"].push_back({{"id", f.id}, {"title", f.title}, {"text", f.text}});
    for (const auto& i : r.interpretations) v["interpretations"].push_back({{"question", i.question}, {"reading", i.reading}});
    v["sections"].push_back({{"title", r.title}, {"markdown", r.markdown}});
  }
  return v;
}

}  // namespace

std::map<std::string, std::string> known_failures() {
  std::map<std::string, std::string> known;
  const json j = embedded_json("reproductions/known_failures.json");
  for (const auto& [id, reason] : j["checks"].items()) known[id] = reason.get<std::string>();
  return known;
}

Report run_reproductions(const ReproduceOptions& options, const std::vector<std::string>& only) {
  const auto start = std::chrono::steady_clock::now();
  for (const auto& id : only) reproductions().get(id);  // throws "unknown reproduction ..." with the known ones
  Report report;
  for (const auto& r : reproductions().entries()) {
    if (!only.empty() && std::find(only.begin(), only.end(), r.name) == only.end()) continue;
    if (options.interrupt && options.interrupt->load()) {
      report.interrupted = true;
      break;
    }
    if (!options.quiet) std::fprintf(stderr, "reproduce: %s\n", r.description.c_str());
    ReproductionResult result = run_reproduction(r.name, options);
    if (!options.quiet) std::fprintf(stderr, "reproduce: %s done in %.1f s\n", r.name.c_str(), result.seconds);
    report.interrupted = report.interrupted || result.interrupted;
    report.results.push_back(std::move(result));
    if (report.interrupted) break;
  }
  for (const auto& r : report.results)
    for (const auto& c : r.checks) {
      if (c.outcome == Outcome::kPass) ++report.passed;
      else if (c.outcome == Outcome::kFail) ++report.failed;
      else ++report.skipped;
    }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const auto known = known_failures();
  const SharedMeshTable shared = shared_mesh_table(experiments::shared_folder());
  report.json = {{"hexshape", experiments::build_info()},
                 {"machine", experiments::machine_info()},
                 {"date", experiments::utc_timestamp()},
                 {"mode", options.quick ? "quick" : "full"},
                 {"seconds", report.seconds},
                 {"interrupted", report.interrupted},
                 {"passed", report.passed},
                 {"failed", report.failed},
                 {"skipped", report.skipped},
                 {"shared_meshes", shared.json}};
  for (const auto& r : report.results) report.json["reproductions"][r.id] = reproduction_json(r, known);
  const std::string where = "reproductions/report.md";
  const auto blocks = split_blocks(embedded_files().at(where));
  report.markdown = render(blocks.at(0).second, report_values(report, options, known, shared.markdown), where);
  return report;
}

void write_report(const Report& report, const ReproduceOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  mesh::write_file_atomically(options.out_dir / "report.json", report.json.dump(2) + "\n");
  mesh::write_file_atomically(options.out_dir / "report.md", report.markdown);
}

}  // namespace hexshape::reproductions
