#include "reproductions/report.hpp"

#include "experiments/mesh_source.hpp"
#include "experiments/provenance.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "reproductions/embedded.hpp"
#include "reproductions/shared_meshes.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <sstream>

namespace hexshape::reproductions {
namespace {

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

}  // namespace

std::map<std::string, std::string> known_failures() {
  std::map<std::string, std::string> known;
  const nlohmann::json j = embedded_json("reproductions/known_failures.json");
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
  const nlohmann::json build = experiments::build_info(), machine = experiments::machine_info();
  const SharedMeshTable shared = shared_mesh_table(experiments::shared_folder());

  // report.json
  nlohmann::json j = {{"hexshape", build},
                      {"machine", machine},
                      {"date", experiments::utc_timestamp()},
                      {"mode", options.quick ? "quick" : "full"},
                      {"seconds", report.seconds},
                      {"interrupted", report.interrupted},
                      {"passed", report.passed},
                      {"failed", report.failed},
                      {"skipped", report.skipped},
                      {"shared_meshes", shared.json}};
  for (const auto& r : report.results) {
    nlohmann::json checks = nlohmann::json::array();
    for (const auto& c : r.checks) {
      nlohmann::json cj = to_json(c);
      if (known.count(c.id)) cj["known_failure"] = known.at(c.id);
      checks.push_back(cj);
    }
    nlohmann::json interpretations = nlohmann::json::array();
    for (const auto& i : r.interpretations)
      interpretations.push_back({{"id", i.id}, {"question", i.question}, {"reading", i.reading}});
    nlohmann::json findings = nlohmann::json::array();
    for (const auto& f : r.findings)
      findings.push_back({{"id", f.id}, {"title", f.title}, {"text", f.text}, {"data", f.data}});
    j["reproductions"][r.id] = {{"title", r.title}, {"seconds", r.seconds}, {"checks", checks},
                                {"findings", findings}, {"interpretations", interpretations}, {"data", r.data}};
  }
  report.json = j;

  // report.md
  std::ostringstream md;
  md << "# Reproduction of Knupp (2003), \"A method for hexahedral mesh shape optimization\"\n\n";
  md << "hexshape " << build["version"].get<std::string>() << ", commit "
     << (build["git_commit"].is_null() ? std::string("unknown") : build["git_commit"].get<std::string>())
     << (build["git_dirty"] == true ? " (with uncommitted changes)" : "") << "; "
     << (machine["cpu_model"].is_null() ? std::string("unknown CPU") : machine["cpu_model"].get<std::string>()) << ", "
     << machine["cores"] << " cores; " << j["date"].get<std::string>() << ".\n\n";
  md << "Mode: **" << (options.quick ? "quick" : "full") << "**" << (options.quick ? " (every reproduction at reduced size; `hexshape reproduce` without --quick runs all of it)" : "")
     << ". " << report.passed << " checks pass, " << report.failed << " fail, " << report.skipped << " skipped; "
     << fmt(report.seconds, 3) << " s." << (report.interrupted ? " **Interrupted**: only what finished is reported." : "")
     << "\n\n";

  md << "## Checks\n\n";
  MarkdownTable ct({"check", "outcome", "measured", "criterion"});
  for (const auto& r : report.results)
    for (const auto& c : r.checks)
      ct.row({"`" + c.id + "`", "**" + to_string(c.outcome) + "**" + (known.count(c.id) && c.outcome == Outcome::kFail ? " (known)" : ""),
              one_line(c.measured.empty() ? c.note
                       : c.outcome == Outcome::kSkip && !c.note.empty() ? c.measured + " (" + c.note + ")"
                                                                        : c.measured),
              one_line(c.criterion)});
  md << ct.str() << "\n";
  bool any_failure = false;
  for (const auto& r : report.results)
    for (const auto& c : r.checks)
      if (c.outcome == Outcome::kFail) {
        if (!any_failure) md << "Failures:\n\n";
        any_failure = true;
        md << "- `" << c.id << "`: " << one_line(c.note.empty() ? c.measured : c.note)
           << (known.count(c.id) ? " (known failure: " + known.at(c.id) + ")" : "") << "\n";
      }
  if (any_failure) md << "\n";

  md << "## Findings\n\nWhere the paper's method as written falls short on these meshes, and what hexshape offers "
        "instead. Findings are measured like checks but are not claims of the paper, so they neither pass nor fail.\n\n";
  bool any_finding = false;
  for (const auto& r : report.results)
    for (const auto& f : r.findings) {
      any_finding = true;
      md << "### " << f.title << " (`" << f.id << "`)\n\n" << f.text << "\n\n";
    }
  if (!any_finding) md << "None in this run.\n\n";

  {
    const nlohmann::json peers = paper_data("peers");
    md << "## Peers\n\nOther implementations' figures, as data in `reproductions/paper/peers.json` with their source (never "
          "used by a check), and where this report sets ours beside them:\n\n";
    MarkdownTable pt({"peer run", "method", "mesh", "figures", "source", "beside ours in"});
    for (const auto& run : peers["runs"]) {
      std::string figures;
      for (const auto& [key, value] : run.items())
        if (value.is_number() || (value.is_array() && !value.empty() && value[0].is_number()) ||
            (value.is_array() && !value.empty() && value[0].is_array()))
          figures += (figures.empty() ? "" : "; ") + key + " " + value.dump();
      std::string id = "`";  // appended, not "`" + ...: GCC 12 warns falsely (-Wrestrict) on that
      id += run["id"].get<std::string>();
      id += '`';
      pt.row({id, run["method"].get<std::string>(), run["mesh"].get<std::string>(), figures,
              run["source"].get<std::string>(), run["shown_in"].get<std::string>()});
    }
    md << pt.str() << "\n";
  }

  md << "## Interpretations\n\nEvery ambiguity of `REPRODUCTION-NOTES.md` (and a few more found on the way), with the "
        "reading used and why.\n\n";
  for (const auto& r : report.results)
    for (const auto& i : r.interpretations) md << "- **" << i.question << "** " << i.reading << "\n";
  md << "- **Tangled, inverted.** Tangled = some corner determinant det(A_k) <= 0 (the paper's definition); no optimizer "
        "here accepts a tangled iterate except Laplace, which reports it. Inverted elements (a weaker notion) are not "
        "tested.\n";
  md << "- **Figures 2–3 (quad level sets, convexity) and Table II / Figure 1 (hex gallery).** Not reproduced by this "
        "report: they are studies of their own (experiment types \"level-set\" and \"convexity\", the hex gallery), "
        "run with `hexshape run`; their plots are in the Figures section below.\n";
  md << "- **The quad objective** (F with kappa/2 and 1/(4N)) is what the metrics compute for quad meshes; no "
        "reproduction here uses it.\n";
  md << "- **The time limit q.** Wall seconds of the optimization; every limit in these experiments is far above what "
        "the runs need, so none binds (a run that hit it would say time-limit in its status).\n\n";

  for (const auto& r : report.results) md << "## " << r.title << "\n\n" << r.markdown << "\n";

  md << "## Shared meshes\n\nQuality of every mesh in the shared folder (`hexshape quality`): worst κ/n = max over "
        "elements of the worst corner κ/n, shape f = the paper's f_n, SJ = scaled Jacobian, F = the paper's objective "
        "over all elements.\n\n"
     << shared.markdown << "\n";

  const std::vector<std::string> plots = plots_under(options.out_dir);
  md << "## Figures\n\nFigures: see [figures.md](figures.md) (written by plots/make_all.sh, run by scripts/reproduce.sh, "
        "into this folder; it reads report.json and the experiment folders beside it).\n\n";
  if (plots.empty()) md << "No image under the output folder yet.\n";
  else md << "Images under the output folder when this report was written:\n\n";
  for (const auto& p : plots) md << "- [" << p << "](" << p << ")\n";
  md << "\n## Checks in detail\n\n";
  for (const auto& r : report.results)
    for (const auto& c : r.checks) {
      md << "### `" << c.id << "`: " << to_string(c.outcome) << "\n\n";
      md << "- Paper: " << one_line(c.claim) << "\n";
      md << "- Criterion: " << one_line(c.criterion) << "\n";
      md << "- Why this tolerance: " << one_line(c.why) << "\n";
      if (!c.measured.empty()) md << "- Measured: " << one_line(c.measured) << "\n";
      if (!c.note.empty()) md << "- Note: " << one_line(c.note) << "\n";
      if (known.count(c.id))
        md << (c.outcome == Outcome::kFail ? "- Known failure: " + known.at(c.id)
                                           : "- Listed as a known failure (" + known.at(c.id) + ") but did not fail here")
           << "\n";
      md << "\n";
    }
  report.markdown = md.str();
  return report;
}

void write_report(const Report& report, const ReproduceOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  mesh::write_file_atomically(options.out_dir / "report.json", report.json.dump(2) + "\n");
  mesh::write_file_atomically(options.out_dir / "report.md", report.markdown);
}

}  // namespace hexshape::reproductions
