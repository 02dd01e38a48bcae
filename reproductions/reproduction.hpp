#pragma once
// The reproductions of the paper's results. Each is data plus one C++ function:
//   reproductions/<id>/experiments.json  the experiment files it runs (experiments/*.json, run with
//                                        the same runner as `hexshape run`), each with the patch
//                                        the quick mode merges over it, and its settings
//   reproductions/<id>/report.md         the prose: its section of report.md, its findings and
//                                        interpretations, filled from the measured values
//   a checks table                       id, claim, criterion, why, measured (templates) and a
//                                        predicate on the measured values
//   measure()                            runs the experiments and computes the measured values
// and one line in the registry (reproduction.cpp). The quick mode runs every reproduction at
// reduced size for CI; what it leaves out is said in the report.
#include "experiments/runner.hpp"
#include "mesh/registry.hpp"
#include "reproductions/check.hpp"
#include "reproductions/template.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hexshape::reproductions {

struct ReproduceOptions {
  std::filesystem::path out_dir;  // each experiment writes to out_dir/<experiment name>/; empty: none
  bool quick = false;
  int threads = 0;                // for configurations that use all threads; 0 = all
  bool quiet = false;
  const std::atomic<bool>* interrupt = nullptr;
};

struct Interpretation {
  std::string id;          // "ambiguity-1"
  std::string question;    // the ambiguity
  std::string reading;     // the interpretation chosen, with the reason
};

// What the reproduction found beyond the paper's claims: where the paper's method as written falls
// short on our meshes and what does better. A finding is reported with its figures; it is never
// a check, so it cannot fail.
struct Finding {
  std::string id;     // "table3.paper-method-cutoff"
  std::string title;  // one line
  std::string text;   // Markdown: the figures and the explanation
  nlohmann::json data = nlohmann::json::object();
};

struct ReproductionResult {
  std::string id;
  std::string title;
  std::string markdown;    // this reproduction's section of report.md
  std::vector<Check> checks;
  std::vector<Interpretation> interpretations;
  std::vector<Finding> findings;
  nlohmann::json data = nlohmann::json::object();
  double seconds = 0;
  bool interrupted = false;
};

// The experiments of one reproduction (reproductions/<id>/experiments.json) in one mode.
class Experiments {
 public:
  Experiments(const std::string& id, const ReproduceOptions& options);
  // The manifest's "settings", with their "quick" patch merged over them in the quick mode.
  const nlohmann::json& settings() const { return settings_; }
  // Whether `key` runs in this mode (its "modes", default both).
  bool runs(const std::string& key) const;
  // The experiment file of `key` with this mode's patch merged over it.
  nlohmann::json spec(const std::string& key) const;
  // Runs spec(key), or `spec` (an edited spec(key)); remembers whether a run was interrupted.
  experiments::ExperimentResult run(const std::string& key);
  experiments::ExperimentResult run(const std::string& key, const nlohmann::json& spec);
  // Runs spec(key) when its type is not "optimize" (a study: "mesh-study", ...) through its
  // experiment type, results.json beside its files as `hexshape run` writes them; returns the
  // type's result (results.json's "result").
  nlohmann::json run_study(const std::string& key);
  bool interrupted() const { return interrupted_; }
  // "table3-meshes/trace-000.csv" when there is an output folder, else "".
  std::string output_link(const nlohmann::json& spec, const std::string& file) const;

 private:
  const nlohmann::json& entry(const std::string& key) const;
  std::string where_;
  ReproduceOptions options_;
  nlohmann::json manifest_, settings_;
  bool interrupted_ = false;
};

// RFC 7386 merge patch, and an object whose keys are indices ("1") patches those elements of an
// array, so a patch can shorten one axis of a sweep without restating the others.
void merge_patch(nlohmann::json& target, const nlohmann::json& patch, const std::string& where);

// One row of a checks table. The texts are templates rendered in the check's scope (the measured
// values, and with `each` one element of the array of that name). `decide` gives the outcome
// and may replace the measured text; its note is a template too.
struct Verdict {
  Outcome outcome = Outcome::kFail;
  std::string note;
  std::optional<std::string> measured;
};
struct CheckRule {
  std::string id, each, claim, criterion, why, measured;
  Verdict (*decide)(const Scope& scope) = nullptr;
  std::string data;  // path of the check's data in its scope; empty: none
};
inline Verdict verdict(bool pass, std::string note = "") { return {pass ? Outcome::kPass : Outcome::kFail, std::move(note), {}}; }

// Evaluates a checks table on measured values. Consecutive rules with the same `each` are made
// element by element (every check of the first mesh, then of the second).
std::vector<Check> evaluate_checks(const std::vector<CheckRule>& rules, const nlohmann::json& values, const std::string& where);

struct Reproduction {
  nlohmann::json (*measure)(Experiments& experiments);  // the measured values
  const std::vector<CheckRule>& (*checks)();
};
// Every reproduction, by id; the description is its title in the report.
const Registry<Reproduction>& reproductions();

// Measures, checks and renders reproductions/<id>/report.md.
ReproductionResult run_reproduction(const std::string& id, const ReproduceOptions& options);

// Shorthands for the run's final worst-corner kappa/3 etc. (record.result).
double worst_before(const experiments::RunRecord& r);
double worst_after(const experiments::RunRecord& r);
// A figure that may be missing: the number, or null.
nlohmann::json number_or_null(double v);
// A paper file's "claims" [{id, text}] as {id: text}.
nlohmann::json claims_by_id(const nlohmann::json& paper);

}  // namespace hexshape::reproductions
