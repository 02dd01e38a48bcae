#include "reproductions/reproduction.hpp"

#include "reproductions/embedded.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace hexshape::reproductions {

// Defined in reproductions/<id>/<id>.cpp.
Reproduction real_meshes_reproduction();
Reproduction section5_reproduction();
Reproduction table3_reproduction();
Reproduction table4_reproduction();

const Registry<Reproduction>& reproductions() {
  static const Registry<Reproduction> registry(
      "reproduction",
      {
          {"real-meshes", "Issue 12: real hex meshes, every optimizer x boundary fixed | slide x objective, beside published results",
           real_meshes_reproduction()},
          {"section5", "Section 5: the uniform and the perturbed unit-cube grid", section5_reproduction()},
          {"table3", "Table III: an unstructured mesh with a few bad elements", table3_reproduction()},
          {"table4", "Table IV: CPU time against mesh size", table4_reproduction()},
      });
  return registry;
}

namespace {

using nlohmann::json;

Check make_one(const CheckRule& rule, const Scope& scope, const std::string& where) {
  const std::string at = where + ": check " + rule.id;
  Check c = make_check(render(rule.id, scope, at), render(rule.claim, scope, at), render(rule.criterion, scope, at),
                       render(rule.why, scope, at));
  const Verdict v = rule.decide(scope);
  c.outcome = v.outcome;
  c.measured = render(v.measured ? *v.measured : rule.measured, scope, at);
  c.note = render(v.note, scope, at);
  if (!rule.data.empty()) c.data = scope.at(rule.data);
  return c;
}

std::string rstrip(std::string s) {
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

// "first line\nthe rest" -> {first line, the rest}
std::pair<std::string, std::string> title_and_text(const std::string& rendered) {
  const std::size_t nl = rendered.find('\n');
  if (nl == std::string::npos) return {rendered, ""};
  return {rendered.substr(0, nl), rstrip(rendered.substr(nl + 1))};
}

void render_blocks(const std::string& id, const json& values, ReproductionResult& out) {
  const std::string where = "reproductions/" + id + "/report.md";
  const Scope scope(values);
  for (const auto& [name, text] : split_blocks(embedded_files().at(where))) {
    const std::size_t colon = name.find(':');
    const std::string kind = name.substr(0, colon), block_id = colon == std::string::npos ? "" : name.substr(colon + 1);
    if (kind == "report") {
      out.markdown = rstrip(render(text, scope, where)) + "\n\n";
    } else if (kind == "finding") {
      const json* f = values.contains("findings") && values["findings"].contains(block_id) ? &values["findings"][block_id] : nullptr;
      if (!f) continue;  // not measured in this run
      const auto [title, body] = title_and_text(render(text, Scope(scope, *f), where + ": " + name));
      out.findings.push_back({block_id, title, body, f->value("data", json::object())});
    } else if (kind == "interpretation") {
      const auto [question, reading] = title_and_text(render(text, scope, where + ": " + name));
      out.interpretations.push_back({block_id, question, reading});
    } else {
      throw std::logic_error(where + ": unknown block '" + name + "' (report, finding:ID, interpretation:ID)");
    }
  }
}

}  // namespace

std::vector<Check> evaluate_checks(const std::vector<CheckRule>& rules, const json& values, const std::string& where) {
  std::vector<Check> checks;
  const Scope top(values);
  for (std::size_t first = 0; first < rules.size();) {
    std::size_t last = first;
    while (last < rules.size() && rules[last].each == rules[first].each) ++last;
    if (rules[first].each.empty()) {
      for (std::size_t i = first; i < last; ++i) checks.push_back(make_one(rules[i], top, where));
    } else {
      for (const json& element : top.at(rules[first].each))
        for (std::size_t i = first; i < last; ++i) checks.push_back(make_one(rules[i], Scope(top, element), where));
    }
    first = last;
  }
  return checks;
}

ReproductionResult run_reproduction(const std::string& id, const ReproduceOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const auto entry = reproductions().get(id);
  Experiments experiments(id, options);
  json values = entry.value.measure(experiments);
  values["quick"] = options.quick;
  ReproductionResult out;
  out.id = id;
  out.title = entry.description;
  out.checks = evaluate_checks(entry.value.checks(), values, "reproductions/" + id);
  render_blocks(id, values, out);
  out.data = values.value("data", json::object());
  out.interrupted = experiments.interrupted();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

double worst_before(const experiments::RunRecord& r) { return r.result.before.condition.max; }
double worst_after(const experiments::RunRecord& r) { return r.result.after.condition.max; }
json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json claims_by_id(const json& paper) {
  json claims = json::object();
  for (const auto& c : paper["claims"]) claims[c["id"].get<std::string>()] = c["text"];
  return claims;
}

}  // namespace hexshape::reproductions
