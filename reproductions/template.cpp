#include "reproductions/template.hpp"

#include "reproductions/check.hpp"

#include <cmath>
#include <regex>
#include <stdexcept>

namespace hexshape::reproductions {
namespace {

using nlohmann::json;

struct Node {
  enum Kind { kText, kValue, kSection, kInverted } kind = kText;
  std::string text;    // the text, or the name of a value or section
  std::string format;  // after ':' in a value
  std::vector<Node> children;
};

[[noreturn]] void fail(const std::string& where, std::size_t line, const std::string& what) {
  throw std::logic_error(where + ":" + std::to_string(line) + ": " + what);
}

// Drops every line that holds only a section tag or a comment, keeping the tag.
std::string drop_standalone_lines(std::string_view text) {
  static const std::regex standalone(R"(^[ \t]*(\{\{[#^/!][^}]*\}\})[ \t]*$)");
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    const bool last = end == std::string_view::npos;
    if (last) end = text.size();
    const std::string line(text.substr(start, end - start));
    std::smatch m;
    if (std::regex_match(line, m, standalone)) out += m[1].str();
    else out += line + (last ? "" : "\n");
    start = end + 1;
  }
  return out;
}

std::vector<Node> parse(const std::string& text, const std::string& where) {
  std::vector<std::vector<Node>> stack(1);
  std::vector<std::pair<std::string, std::size_t>> open;  // section name, line
  std::size_t pos = 0, line = 1;
  auto count_lines = [&](std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) line += text[i] == '\n';
  };
  while (pos < text.size()) {
    const std::size_t tag = text.find("{{", pos);
    if (tag != pos) {
      const std::size_t end = tag == std::string::npos ? text.size() : tag;
      stack.back().push_back({Node::kText, text.substr(pos, end - pos), "", {}});
      count_lines(pos, end);
      pos = end;
      continue;
    }
    const std::size_t close = text.find("}}", tag);
    if (close == std::string::npos) fail(where, line, "'{{' without '}}'");
    const std::string body = text.substr(tag + 2, close - tag - 2);
    pos = close + 2;
    if (body.empty()) fail(where, line, "empty tag");
    const char sigil = body[0];
    const std::string name = sigil == '#' || sigil == '^' || sigil == '/' || sigil == '!' ? body.substr(1) : body;
    if (sigil == '!') continue;
    if (sigil == '#' || sigil == '^') {
      stack.back().push_back({sigil == '#' ? Node::kSection : Node::kInverted, name, "", {}});
      open.emplace_back(name, line);
      stack.emplace_back();
    } else if (sigil == '/') {
      if (open.empty() || open.back().first != name)
        fail(where, line, "{{/" + name + "}} closes " + (open.empty() ? std::string("nothing") : "{{#" + open.back().first + "}}"));
      std::vector<Node> children = std::move(stack.back());
      stack.pop_back();
      stack.back().back().children = std::move(children);
      open.pop_back();
    } else {
      const std::size_t colon = body.find(':');
      stack.back().push_back({Node::kValue, body.substr(0, colon), colon == std::string::npos ? "" : body.substr(colon + 1), {}});
    }
  }
  if (!open.empty()) fail(where, open.back().second, "{{#" + open.back().first + "}} is never closed");
  return std::move(stack.front());
}

bool truthy(const json* v) {
  if (!v || v->is_null()) return false;
  if (v->is_boolean()) return v->get<bool>();
  if (v->is_string()) return !v->get_ref<const std::string&>().empty();  // json::empty() is false for any string
  if (v->is_array()) return !v->empty();
  return true;
}

std::string format_value(const json& v, const std::string& format, const Scope& scope) {
  if (format == "json") return v.dump();
  if (v.is_null()) return fmt(std::nan(""));
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (!v.is_number()) throw std::logic_error("not a number or text: " + v.dump());
  if (format.empty()) return v.is_number_float() ? fmt(v.get<double>()) : v.dump();
  const double x = v.get<double>();
  if (format == "h") return fmt(x / 3600.0, 3) + " h";
  if (format.rfind("vs=", 0) == 0) return fmt_vs(x, scope.number(format.substr(3)));
  if (format[0] == '%') return fmt(100 * x, std::stoi(format.substr(1)));
  if (format[0] == 'f') return fmt_fixed(x, std::stoi(format.substr(1)));
  return fmt(x, std::stoi(format));
}

void escape_in_table_row(std::string& value, const std::string& out) {
  const std::size_t line_start = out.rfind('\n');
  const char first = out.empty() ? '\0' : line_start == std::string::npos ? out[0] : line_start + 1 < out.size() ? out[line_start + 1] : '\0';
  if (first != '|') return;
  for (std::size_t i = 0; (i = value.find('|', i)) != std::string::npos; i += 2) value.replace(i, 1, "\\|");
}

void render_nodes(const std::vector<Node>& nodes, const Scope& scope, const std::string& where, std::string& out) {
  for (const Node& n : nodes) {
    if (n.kind == Node::kText) {
      out += n.text;
    } else if (n.kind == Node::kValue) {
      std::string value;
      try {
        value = format_value(scope.at(n.text), n.format, scope);
      } catch (const std::exception& e) {
        throw std::logic_error(where + ": {{" + n.text + (n.format.empty() ? "" : ":" + n.format) + "}}: " + e.what());
      }
      escape_in_table_row(value, out);
      out += value;
    } else {
      const json* v = scope.find(n.text);
      if (n.kind == Node::kInverted) {
        if (!truthy(v)) render_nodes(n.children, scope, where, out);
      } else if (v && v->is_array()) {
        for (std::size_t i = 0; i < v->size(); ++i) {
          const json meta = {{"@first", i == 0}, {"@last", i + 1 == v->size()}, {"@index", i}};
          render_nodes(n.children, Scope(Scope(scope, meta), (*v)[i]), where, out);
        }
      } else if (truthy(v)) {
        render_nodes(n.children, v->is_object() ? Scope(scope, *v) : scope, where, out);
      }
    }
  }
}

}  // namespace

const json* Scope::find(std::string_view path) const {
  if (path == ".") return chain_.back();
  const std::size_t dot = path.find('.');
  const std::string first(path.substr(0, dot));
  const json* v = nullptr;
  for (auto it = chain_.rbegin(); it != chain_.rend() && !v; ++it)
    if ((*it)->is_object() && (*it)->contains(first)) v = &(**it)[first];
  static const json null_value = nullptr;
  for (std::size_t pos = dot; v && pos != std::string_view::npos;) {
    if (v->is_null()) return &null_value;  // a path through a missing figure is a missing figure
    const std::size_t next = path.find('.', pos + 1);
    const std::string key(path.substr(pos + 1, next == std::string_view::npos ? std::string_view::npos : next - pos - 1));
    if (v->is_object()) v = v->contains(key) ? &(*v)[key] : nullptr;
    else if (v->is_array() && !key.empty() && key.find_first_not_of("0123456789") == std::string::npos)
      v = std::stoul(key) < v->size() ? &(*v)[std::stoul(key)] : nullptr;
    else v = nullptr;
    pos = next;
  }
  return v;
}

const json& Scope::at(std::string_view path) const {
  if (const json* v = find(path)) return *v;
  throw std::logic_error("no value '" + std::string(path) + "'");
}

bool Scope::flag(std::string_view path) const { return truthy(find(path)); }

std::string render(std::string_view text, const Scope& scope, const std::string& where) {
  std::string out;
  render_nodes(parse(drop_standalone_lines(text), where), scope, where, out);
  return out;
}

std::vector<std::pair<std::string, std::string>> split_blocks(std::string_view text) {
  static const std::regex marker(R"(^<!-- block (\S+) -->$)");
  std::vector<std::pair<std::string, std::string>> blocks;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string line(text.substr(start, end - start));
    std::smatch m;
    if (std::regex_match(line, m, marker)) blocks.emplace_back(m[1].str(), "");
    else if (!blocks.empty()) blocks.back().second += line + "\n";
    start = end + 1;
  }
  return blocks;
}

}  // namespace hexshape::reproductions
