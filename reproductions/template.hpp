#pragma once
// The reports' prose lives in Markdown templates (reproductions/<id>/report.md, the checks'
// texts) filled from the measured values, a JSON object the reproduction's C++ computes. The
// syntax is a subset of Mustache with number formats:
//
//   {{name}}  {{a.b.0}}  {{.}}      a value (dotted path, looked up from the innermost scope out);
//                                   numbers as fmt(v) (4 significant digits), integers exactly,
//                                   null as "–", also below a null ({{fast.wall}} when fast is null);
//                                   a missing name is an error (a typo must not vanish)
//   {{x:3}}   {{x:%2}}   {{x:f2}}   3 significant digits; 100·x to 2 digits; 2 decimals
//   {{x:vs=ref}}                    fmt_vs(x, ref): as many digits as keep x on its side of ref
//   {{x:h}}   {{x:json}}            seconds as "fmt(x / 3600, 3) h"; the JSON text
//   {{#s}}…{{/s}}                   an array: once per element (its scope, with @first, @last,
//                                   @index); false, null, "", [] or missing: nothing; else once
//   {{^s}}…{{/s}}                   once when s is false, null, "", [] or missing
//   {{! comment}}
//
// A line holding only a section tag or a comment is dropped with its newline, so loops can sit on
// lines of their own between table rows. In a table row (a line starting with '|') '|' in a value
// is escaped, as MarkdownTable does.
#include <nlohmann/json.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace hexshape::reproductions {

// A chain of JSON objects, innermost last; a name is looked up from the innermost out.
class Scope {
 public:
  explicit Scope(const nlohmann::json& root) : chain_{&root} {}
  Scope(const Scope& outer, const nlohmann::json& inner) : chain_(outer.chain_) { chain_.push_back(&inner); }

  const nlohmann::json* find(std::string_view path) const;
  // Throws std::logic_error naming the path when it is missing.
  const nlohmann::json& at(std::string_view path) const;
  double number(std::string_view path) const { return at(path).get<double>(); }
  bool flag(std::string_view path) const;  // truthy as in a section

 private:
  std::vector<const nlohmann::json*> chain_;
};

// `where` names the template in error messages ("reproductions/table3/report.md").
std::string render(std::string_view text, const Scope& scope, const std::string& where);
inline std::string render(std::string_view text, const nlohmann::json& values, const std::string& where) {
  return render(text, Scope(values), where);
}

// A template file cut into blocks at lines "<!-- block NAME -->"; NAME -> text (without the
// marker line). Text before the first marker is a comment for the reader and is dropped.
std::vector<std::pair<std::string, std::string>> split_blocks(std::string_view text);

}  // namespace hexshape::reproductions
