#pragma once
// `hexshape reproduce` without the command line: runs the reproductions, then writes report.md
// (each paper table beside ours, every check PASS/FAIL/SKIP with the measured figures and why
// its tolerance, the interpretation chosen for every ambiguity, the quality of every shared
// mesh, links to plots found under the output folder) and report.json, atomically.
#include "reproductions/reproduction.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace hexshape::reproductions {

struct Report {
  std::vector<ReproductionResult> results;
  int passed = 0, failed = 0, skipped = 0;
  bool interrupted = false;
  double seconds = 0;
  nlohmann::json json;
  std::string markdown;
};

// `only`: reproduction ids to run (empty: all). Unknown ids throw InputError.
Report run_reproductions(const ReproduceOptions& options, const std::vector<std::string>& only = {});
// Writes report.md and report.json into options.out_dir.
void write_report(const Report& report, const ReproduceOptions& options);

// reproductions/known_failures.json: check id -> reason.
std::map<std::string, std::string> known_failures();

}  // namespace hexshape::reproductions
