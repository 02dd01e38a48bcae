// Issue 12's real-mesh study: every optimizer x boundary fixed | slide x objective on the shared
// real meshes (beside the published optimized meshes) and the shared Mesquite and gmsh hex meshes,
// checked against the targets. Measures; the prose is report.md beside this file.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"

#include <cmath>
#include <limits>

namespace hexshape::reproductions {
namespace {

using nlohmann::json;

double num(const json& v, double fallback = std::nan("")) { return v.is_number() ? v.get<double>() : fallback; }

// One run, flattened for the tables and the checks.
json run_row(const json& r) {
  const json& a = r["after"];
  const json& d = r["deviation"];
  const bool has = a.is_object();
  return {{"id", r["id"]},
          {"optimizer", r["optimizer"]},
          {"boundary", r["boundary"]},
          {"metric", r["metric"]},
          {"method", r["optimizer"].get<std::string>() + " / " + r["boundary"].get<std::string>() + " / " +
                         r["metric"].get<std::string>()},
          {"outcome", r["outcome"]},
          {"reason", r["reason"]},
          {"tangled", has ? a["tangled"] : json(nullptr)},
          {"min_sj", has ? a["min_scaled_jacobian"] : json(nullptr)},
          {"worst", has ? a["worst_condition"] : json(nullptr)},
          {"mean", has ? a["mean_condition"] : json(nullptr)},
          {"dev_max", d.is_object() ? d["max"] : json(nullptr)},
          {"dev_mean", d.is_object() ? d["mean"] : json(nullptr)},
          {"wall", r["wall_seconds"]},
          {"cpu", r["cpu_seconds"]},
          {"untangled", has && r["outcome"] == "optimized" && a["tangled"] == 0}};
}

// The untangled run with the highest min SJ (ties: the lower worst kappa/3) among those `keep`
// accepts; null when there is none.
template <class Keep>
json best_run(const json& runs, Keep keep) {
  const json* best = nullptr;
  for (const json& r : runs) {
    if (!r["untangled"].get<bool>() || !keep(r)) continue;
    if (!best || num(r["min_sj"]) > num((*best)["min_sj"]) ||
        (num(r["min_sj"]) == num((*best)["min_sj"]) && num(r["worst"]) < num((*best)["worst"])))
      best = &r;
  }
  return best ? *best : json(nullptr);
}

json figures_row(const json& f) {
  return {{"tangled", f["tangled"]}, {"min_sj", f["min_scaled_jacobian"]}, {"worst", f["worst_condition"]},
          {"mean", f["mean_condition"]}};
}

// The peers' fixed-boundary figures on this mesh (reproductions/paper/peers.json, "study_mesh").
json peers_on(const json& peers, const std::string& label) {
  json out = json::array();
  for (const json& p : peers["runs"])
    if (p.value("study_mesh", std::string()) == label)
      out.push_back({{"id", p["id"]}, {"method", p["method"]}, {"worst", p["worst_condition"]},
                     {"min_sj", p["min_scaled_jacobian"]}});
  return out;
}

json measure(Experiments& ex) {
  json v = {{"spec", ex.spec("study")}};
  const json result = ex.run_study("study");
  const json peers = paper_data("peers");
  v["meshes"] = json::array();
  v["tangled_inputs"] = json::array();
  v["published_meshes"] = json::array();
  v["untangled_inputs"] = json::array();
  v["peer_meshes"] = json::array();
  v["interrupted"] = result.value("status", std::string()) == "interrupted";
  // The skip rules once each (the result lists every combination they left out).
  v["skipped"] = json::array();
  for (const json& sk : result["skipped"]) {
    bool seen = false;
    for (json& rule : v["skipped"])
      if (rule["optimizer"] == sk.value("optimizer", json()) && rule["metric"] == sk.value("metric", json()) &&
          rule["reason"] == sk["reason"]) {
        rule["runs"] = rule["runs"].get<int>() + 1;
        seen = true;
      }
    if (!seen)
      v["skipped"].push_back({{"optimizer", sk.value("optimizer", json())}, {"metric", sk.value("metric", json())},
                              {"reason", sk["reason"]}, {"runs", 1}});
  }
  v["runs"] = result["runs"].size();
  for (const json& m : result["meshes"]) {
    const std::string label = m["label"].get<std::string>();
    json row = {{"label", label}, {"file", m["file"]}, {"cells", m["cells"]}, {"input", figures_row(m["input"])},
                {"published", nullptr}, {"runs", json::array()}};
    for (const json& r : result["runs"])
      if (r["mesh"] == label) row["runs"].push_back(run_row(r));
    const json& runs = row["runs"];
    int untangled = 0, cannot = 0, errors = 0, silent = 0, slide = 0, slide_untangled = 0;
    double fewest_left = std::numeric_limits<double>::infinity();
    for (const json& r : runs) {
      untangled += r["untangled"].get<bool>();
      cannot += r["outcome"] == "cannot untangle";
      errors += r["outcome"] == "error" || r["outcome"] == "interrupted";
      silent += r["outcome"] == "optimized" && r["tangled"] != 0;  // a tangled mesh returned as a success
      if (r["boundary"] == "slide") {
        ++slide;
        slide_untangled += r["untangled"].get<bool>();
        if (r["tangled"].is_number()) fewest_left = std::min(fewest_left, r["tangled"].get<double>());
      }
    }
    row["counts"] = {{"runs", runs.size()}, {"untangled", untangled}, {"cannot_untangle", cannot}, {"errors", errors},
                     {"silently_tangled", silent}, {"slide", slide}, {"slide_untangled", slide_untangled},
                     {"slide_fewest_left", std::isfinite(fewest_left) ? json(fewest_left) : json(nullptr)}};
    row["best_fixed"] = best_run(runs, [](const json& r) { return r["boundary"] == "fixed"; });
    row["best_slide"] = best_run(runs, [](const json& r) { return r["boundary"] == "slide"; });
    row["best_any"] = best_run(runs, [](const json&) { return true; });
    const int tangled_in = m["input"]["tangled"].get<int>();
    row["tangled_input"] = tangled_in > 0;
    if (tangled_in > 0) v["tangled_inputs"].push_back(row);

    if (m["published"].is_object()) {
      const json& p = m["published"];
      json pub = figures_row(p["figures"]);
      pub["by"] = p["by"];
      pub["dev_max"] = p["deviation"]["max"];
      pub["dev_mean"] = p["deviation"]["mean"];
      row["published"] = pub;
      const double hausdorff = num(pub["dev_max"]);
      // Within the published boundary's Hausdorff distance, the best min SJ.
      row["best_within_published"] = best_run(runs, [&](const json& r) {
        return r["boundary"] == "slide" && num(r["dev_max"], std::numeric_limits<double>::infinity()) <= hausdorff;
      });
      v["published_meshes"].push_back(row);
    }
    if (tangled_in == 0) {
      // Do no harm: every run's min SJ and worst kappa/3 against the input's.
      int worse = 0;
      double lowest_sj = std::numeric_limits<double>::infinity(), highest_worst = 0;
      for (const json& r : runs) {
        if (!r["untangled"].get<bool>()) continue;
        lowest_sj = std::min(lowest_sj, num(r["min_sj"]));
        highest_worst = std::max(highest_worst, num(r["worst"]));
        worse += num(r["min_sj"]) < num(m["input"]["min_scaled_jacobian"]) || num(r["worst"]) > num(m["input"]["worst_condition"]);
      }
      row["harm"] = {{"worse_runs", worse},
                     {"lowest_sj", std::isfinite(lowest_sj) ? json(lowest_sj) : json(nullptr)},
                     {"highest_worst", untangled > 0 ? json(highest_worst) : json(nullptr)}};
      v["untangled_inputs"].push_back(row);
    }
    const json on = peers_on(peers, label);
    if (!on.empty()) {
      row["peers"] = on;
      double best_peer_sj = -1, best_peer_worst = std::numeric_limits<double>::infinity();
      for (const json& p : on) {
        best_peer_sj = std::max(best_peer_sj, num(p["min_sj"]));
        best_peer_worst = std::min(best_peer_worst, num(p["worst"]));
      }
      row["peer_bar"] = {{"min_sj", best_peer_sj}, {"worst", best_peer_worst}};
      // The fixed run that meets both bars, else the best fixed run by min SJ.
      row["fixed_meeting_peers"] = best_run(runs, [&](const json& r) {
        return r["boundary"] == "fixed" && num(r["min_sj"]) >= best_peer_sj && num(r["worst"]) <= best_peer_worst;
      });
      v["peer_meshes"].push_back(row);
    }
    v["meshes"].push_back(row);
    v["data"]["meshes"].push_back({{"label", label}, {"input", row["input"]}, {"published", row["published"]},
                                   {"best_fixed", row["best_fixed"]}, {"best_slide", row["best_slide"]}});
  }
  return v;
}

bool is_run(const json& r) { return r.is_object(); }

const std::vector<CheckRule>& checks() {
  static const std::vector<CheckRule> rules = {
      {"real-meshes.{{label}}.nothing-tangles", "meshes",
       "Nothing tangles, ever: no optimizer returns a tangled mesh as its result on {{label}}.",
       "every run ends with 0 tangled cells, or reports 'cannot untangle' with the cells left; no run fails with an error",
       "a tangled result is either reported for what it is or it is a bug: one silent case fails, so no tolerance",
       "{{counts.runs}} runs: {{counts.untangled}} untangled, {{counts.cannot_untangle}} cannot untangle, "
       "{{counts.errors}} errors or interrupted, {{counts.silently_tangled}} tangled results reported as success",
       [](const Scope& s) {
         return verdict(s.number("counts.silently_tangled") == 0 && s.number("counts.errors") == 0 && s.number("counts.runs") > 0);
       },
       ""},
      {"real-meshes.{{label}}.slide-untangles", "tangled_inputs",
       "`--boundary slide` untangles {{label}} (issue 12, targets: both Livesu inputs and every other polycube mesh).",
       "every slide run ends with 0 tangled cells",
       "untangling is the same stage for every optimizer, so one slide run left tangled is a failure of the target; no "
       "tolerance on a count",
       "{{counts.slide_untangled}} of {{counts.slide}} slide runs untangled (fewest tangled cells left: "
       "{{counts.slide_fewest_left}}; input {{input.tangled}})",
       [](const Scope& s) {
         return verdict(s.number("counts.slide") > 0 && s.number("counts.slide_untangled") == s.number("counts.slide"));
       },
       ""},
      {"real-meshes.{{label}}.beats-published", "published_meshes",
       "With the boundary sliding, min SJ at least the published output's ({{published.by}}) and a boundary Hausdorff "
       "distance no larger (issue 12's target on {{label}}).",
       "some slide run: 0 tangled, two-sided Hausdorff <= the published {{published.dev_max:%3}}% of the diagonal, and "
       "min SJ >= the published {{published.min_sj:3}}",
       "both figures are the published output's own, measured by the same code on both meshes, so the bar is exact",
       "{{#best_within_published}}best within the published Hausdorff: {{method}}, min SJ {{min_sj:3}}, Hausdorff "
       "{{dev_max:%3}}%{{/best_within_published}}{{^best_within_published}}no untangled slide run within the published "
       "Hausdorff{{/best_within_published}}; best slide run overall: {{#best_slide}}{{method}}, min SJ {{min_sj:3}}, Hausdorff "
       "{{dev_max:%3}}%{{/best_slide}}{{^best_slide}}none untangled{{/best_slide}}; published min SJ {{published.min_sj:3}}, "
       "Hausdorff {{published.dev_max:%3}}%",
       [](const Scope& s) {
         const json& b = s.at("best_within_published");
         return verdict(is_run(b) && b["min_sj"].get<double>() >= s.number("published.min_sj"));
       },
       ""},
      {"real-meshes.{{label}}.do-no-harm", "untangled_inputs",
       "Do no harm on {{label}}: no run returns a lower min SJ or a higher worst κ/3 than the input's.",
       "every untangled run: min SJ >= the input's {{input.min_sj:4}} and worst κ/3 <= the input's {{input.worst:4}}",
       "every run uses the fast preset, whose do-no-harm step compares with the same quality code, so the comparison is "
       "exact",
       "{{harm.worse_runs}} of {{counts.runs}} runs worse; lowest min SJ {{harm.lowest_sj:4}}, highest worst κ/3 "
       "{{harm.highest_worst:4}}",
       [](const Scope& s) { return verdict(s.number("harm.worse_runs") == 0 && s.number("counts.runs") > 0); }, ""},
      {"real-meshes.{{label}}.fixed-beats-peers", "peer_meshes",
       "With the boundary fixed, worst κ/3 no higher and min SJ no lower than both Mesquite's condition-number CG and "
       "hexsmoothing's on {{label}} (issue 12).",
       "some fixed run, untangled, with worst κ/3 <= {{peer_bar.worst:5}} and min SJ >= {{peer_bar.min_sj:3}} (the best "
       "peer figure of each)",
       "the peers' figures were measured by hexshape's quality code on the peers' outputs (bench/README.md); they are "
       "printed to 3-5 digits, so the bar is those digits",
       "{{#fixed_meeting_peers}}{{method}}: worst {{worst:5}}, min SJ {{min_sj:3}}{{/fixed_meeting_peers}}"
       "{{^fixed_meeting_peers}}none; best fixed run by min SJ: {{#best_fixed}}{{method}}, min SJ {{min_sj:3}}, worst "
       "{{worst:5}}{{/best_fixed}}{{/fixed_meeting_peers}} (peers: {{#peers}}{{^@first}}; {{/@first}}`{{id}}` "
       "{{worst:5}} / {{min_sj:3}}{{/peers}})",
       [](const Scope& s) { return verdict(is_run(s.at("fixed_meeting_peers"))); }, ""},
  };
  return rules;
}

}  // namespace

Reproduction real_meshes_reproduction() { return {measure, checks}; }

}  // namespace hexshape::reproductions
