#pragma once
// A check decides whether one claim of the paper is reproduced: the measured figures, the
// criterion with its tolerance, and a sentence on why that tolerance. Outcomes: pass, fail, or
// skip (not run in this mode; never counted as a pass).
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hexshape::reproductions {

enum class Outcome { kPass, kFail, kSkip };
std::string to_string(Outcome o);  // PASS | FAIL | SKIP

struct Check {
  std::string id;          // "table3.cube_subdiv.cutoff"
  std::string claim;       // what the paper reports
  std::string criterion;   // what counts as reproduced, with the tolerance
  std::string why;         // why that tolerance
  std::string measured;    // the figures we measured
  Outcome outcome = Outcome::kFail;
  std::string note;        // an explanation (failures, unavailable optimizers, skipped checks)
  nlohmann::json data = nlohmann::json::object();
};

Check make_check(std::string id, std::string claim, std::string criterion, std::string why);
// Sets the outcome from `pass` and the measured text.
void decide(Check& check, bool pass, std::string measured, std::string note = "");
void skip(Check& check, std::string note);

nlohmann::json to_json(const Check& check);

// Number formatting for reports: "%.*g" with `digits` significant digits; "–" for NaN/null.
std::string fmt(double v, int digits = 4);
// As fmt, with as many more digits as it takes for the text to fall on the same side of
// `reference` as v (2.3996 against a cutoff of 2.4 is "2.3996", not "2.4").
std::string fmt_vs(double v, double reference, int digits = 4);
std::string fmt_fixed(double v, int decimals);

// A Markdown table.
class MarkdownTable {
 public:
  explicit MarkdownTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void row(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  std::string str() const;
  bool empty() const { return rows_.empty(); }

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace hexshape::reproductions
