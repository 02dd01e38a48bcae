#include "cli/arguments.hpp"

#include <charconv>
#include <cmath>
#include <iostream>
#include <sstream>

namespace hexshape::cli {

Arguments::Arguments(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), description_(std::move(description)) {}

void Arguments::positional(std::string name, std::string help, std::string* target, bool required) {
  positionals_.push_back({std::move(name), std::move(help), target, required});
}

void Arguments::flag(std::string name, std::string help, bool* target) {
  options_.push_back({std::move(name), "", std::move(help), [target](const std::string&) { *target = true; }, true});
}

void Arguments::option(std::string name, std::string metavar, std::string help,
                       std::function<void(const std::string&)> set) {
  options_.push_back({std::move(name), std::move(metavar), std::move(help), std::move(set), false});
}

void Arguments::option(std::string name, std::string metavar, std::string help, std::string* target) {
  option(std::move(name), std::move(metavar), std::move(help), [target](const std::string& v) { *target = v; });
}

void Arguments::option(std::string name, std::string metavar, std::string help, double* target) {
  const std::string n = name;
  option(std::move(name), std::move(metavar), std::move(help),
         [target, n](const std::string& v) { *target = parse_double(n, v); });
}

void Arguments::option(std::string name, std::string metavar, std::string help, int* target) {
  const std::string n = name;
  option(std::move(name), std::move(metavar), std::move(help),
         [target, n](const std::string& v) { *target = parse_int(n, v); });
}

bool Arguments::parse(const std::vector<std::string>& args) {
  std::size_t next_positional = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::cout << help();
      return false;
    }
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string name = a, value;
      bool inline_value = false;
      if (const auto eq = a.find('='); eq != std::string::npos) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        inline_value = true;
      }
      Option* found = nullptr;
      for (auto& o : options_)
        if (o.name == name) found = &o;
      if (!found) throw UsageError(command_ + ": unknown option " + name + " (see hexshape " + command_ + " --help)");
      if (found->is_flag) {
        if (inline_value) throw UsageError(command_ + ": " + name + " takes no value");
      } else if (!inline_value) {
        if (i + 1 >= args.size()) throw UsageError(command_ + ": " + name + " needs a value (" + found->metavar + ")");
        value = args[++i];
      }
      found->seen = true;
      found->set(value);
      continue;
    }
    if (next_positional >= positionals_.size())
      throw UsageError(command_ + ": unexpected argument '" + a + "' (see hexshape " + command_ + " --help)");
    *positionals_[next_positional++].target = a;
  }
  for (std::size_t p = next_positional; p < positionals_.size(); ++p)
    if (positionals_[p].required)
      throw UsageError(command_ + ": missing " + positionals_[p].name + " (usage: hexshape " + command_ + " " + synopsis_ + ")");
  return true;
}

bool Arguments::given(const std::string& name) const {
  for (const auto& o : options_)
    if (o.name == name) return o.seen;
  return false;
}

std::string Arguments::help() const {
  std::ostringstream out;
  out << "usage: hexshape " << command_ << ' ' << synopsis_ << "\n\n" << description_ << "\n";
  if (!positionals_.empty()) {
    out << "\narguments:\n";
    for (const auto& p : positionals_) out << "  " << p.name << std::string(p.name.size() < 22 ? 22 - p.name.size() : 1, ' ') << p.help << '\n';
  }
  out << "\noptions:\n";
  for (const auto& o : options_) {
    std::string left = o.name + (o.metavar.empty() ? "" : " " + o.metavar);
    std::string text = o.help;
    for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1))
      text.insert(at + 1, std::string(24, ' '));
    out << "  " << left << std::string(left.size() < 22 ? 22 - left.size() : 1, ' ') << text << '\n';
  }
  out << "  --help                show this help\n";
  return out.str();
}

double parse_double(const std::string& option, const std::string& text) {
  double v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v))
    throw UsageError(option + ": expected a number, got '" + text + "'");
  return v;
}

int parse_int(const std::string& option, const std::string& text) {
  int v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size())
    throw UsageError(option + ": expected an integer, got '" + text + "'");
  return v;
}

namespace {
template <class T, class Parse>
std::vector<T> parse_list(const std::string& option, const std::string& text, int count, Parse parse) {
  std::vector<T> values;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    values.push_back(parse(option, text.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (values.size() == 1) values.assign(count, values[0]);
  if (static_cast<int>(values.size()) != count)
    throw UsageError(option + ": expected 1 or " + std::to_string(count) + " comma-separated values, got '" + text + "'");
  return values;
}
}  // namespace

std::vector<int> parse_int_list(const std::string& option, const std::string& text, int count) {
  return parse_list<int>(option, text, count, parse_int);
}
std::vector<double> parse_double_list(const std::string& option, const std::string& text, int count) {
  return parse_list<double>(option, text, count, parse_double);
}

}  // namespace hexshape::cli
