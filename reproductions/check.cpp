#include "reproductions/check.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace hexshape::reproductions {

std::string to_string(Outcome o) {
  switch (o) {
    case Outcome::kPass: return "PASS";
    case Outcome::kFail: return "FAIL";
    case Outcome::kSkip: return "SKIP";
  }
  return "?";
}

Check make_check(std::string id, std::string claim, std::string criterion, std::string why) {
  Check c;
  c.id = std::move(id);
  c.claim = std::move(claim);
  c.criterion = std::move(criterion);
  c.why = std::move(why);
  return c;
}

void decide(Check& check, bool pass, std::string measured, std::string note) {
  check.outcome = pass ? Outcome::kPass : Outcome::kFail;
  check.measured = std::move(measured);
  check.note = std::move(note);
}

void skip(Check& check, std::string note) {
  check.outcome = Outcome::kSkip;
  check.note = std::move(note);
}

nlohmann::json to_json(const Check& c) {
  return {{"id", c.id},           {"outcome", to_string(c.outcome)}, {"claim", c.claim}, {"criterion", c.criterion},
          {"why", c.why},         {"measured", c.measured},          {"note", c.note},   {"data", c.data}};
}

std::string fmt(double v, int digits) {
  if (std::isnan(v)) return "–";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

std::string fmt_vs(double v, double reference, int digits) {
  std::string s = fmt(v, digits);
  if (!std::isfinite(v) || !std::isfinite(reference)) return s;
  while (digits < 17 && (std::strtod(s.c_str(), nullptr) < reference) != (v < reference)) s = fmt(v, ++digits);
  return s;
}

std::string fmt_fixed(double v, int decimals) {
  if (!std::isfinite(v)) return fmt(v);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

std::string MarkdownTable::str() const {
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    out << "|";
    for (const auto& c : cells) {
      std::string s = c;
      for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
      out << " " << s << " |";
    }
    out << "\n";
  };
  line(header_);
  out << "|";
  for (std::size_t i = 0; i < header_.size(); ++i) out << "---|";
  out << "\n";
  for (const auto& r : rows_) line(r);
  return out.str();
}

}  // namespace hexshape::reproductions
