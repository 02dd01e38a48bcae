#pragma once
// The reproductions of the paper's results, each an experiment file (experiments/*.json, run
// here with the same runner as `hexshape run`) plus checks against the paper's numbers
// (reproductions/paper/*.json). The quick mode runs every reproduction at reduced size for CI;
// what it leaves out is said in the report.
#include "experiments/runner.hpp"
#include "reproductions/check.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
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

struct Reproduction {
  std::string id;     // section5 | table4 | table3
  std::string title;
  ReproductionResult (*run)(const ReproduceOptions&);
};
const std::vector<Reproduction>& reproductions();

ReproductionResult reproduce_section5(const ReproduceOptions& options);
ReproductionResult reproduce_table4(const ReproduceOptions& options);
ReproductionResult reproduce_table3(const ReproduceOptions& options);

// Parses an experiment JSON (built from an embedded file) and runs it with results.json,
// summary.csv and traces in out_dir/<name>/.
experiments::ExperimentResult run_spec(const nlohmann::json& spec, const ReproduceOptions& options,
                                       bool keep_meshes = false);
// Keeps the first `count` values of a sweep given as {"path"/"paths", "values"}, or the first
// `count` patches of a list sweep.
void truncate_sweep(nlohmann::json& spec, std::size_t count);
// The run's final worst-corner kappa/3 etc. are in record.result; these are shorthands.
double worst_before(const experiments::RunRecord& r);
double worst_after(const experiments::RunRecord& r);
// "table3-meshes/trace-000.csv" when the file was written.
std::string output_link(const ReproduceOptions& options, const nlohmann::json& spec, const std::string& file);

}  // namespace hexshape::reproductions
