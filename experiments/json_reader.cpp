#include "experiments/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hexshape::experiments {
namespace {

std::string type_name(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::string: return "a string";
    case Json::value_t::array: return "an array";
    case Json::value_t::object: return "an object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "an integer";
    case Json::value_t::number_float: return "a number";
    default: return "something else";
  }
}

std::string show(const Json& v) {
  std::string s = v.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

const Json& empty_object() {
  static const Json empty = Json::object();
  return empty;
}

}  // namespace

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(12);
  out << v;
  return out.str();
}

std::vector<PathStep> parse_path(const std::string& path, const std::string& what) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  auto bad = [&](const std::string& why) -> void {
    throw InputError(what + ": malformed path '" + path + "' (" + why + "; expected keys joined by '.', e.g. mesh.perturb.seed)");
  };
  if (path.empty()) bad("empty");
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) bad("unclosed or empty [ ]");
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) bad("index not a number");
      PathStep s;
      s.index = std::stoi(digits);
      steps.push_back(s);
      i = close + 1;
      if (i < path.size() && path[i] == '.') {
        ++i;
        if (i == path.size()) bad("ends with '.'");
      }
      continue;
    }
    std::size_t end = path.find_first_of(".[", i);
    if (end == std::string::npos) end = path.size();
    if (end == i) bad("empty key");
    steps.push_back({path.substr(i, end - i), -1});
    i = end;
    if (i < path.size() && path[i] == '.') {
      ++i;
      if (i == path.size()) bad("ends with '.'");
    }
  }
  return steps;
}

std::string join_path(const std::string& parent, const std::string& key) {
  if (key.empty()) return parent;
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, int index) { return parent + "[" + std::to_string(index) + "]"; }

const Json* find_at(const Json& root, const std::vector<PathStep>& path) {
  const Json* at = &root;
  for (const PathStep& s : path) {
    if (s.index >= 0) {
      if (!at->is_array() || s.index >= static_cast<int>(at->size())) return nullptr;
      at = &(*at)[s.index];
    } else {
      if (!at->is_object()) return nullptr;
      const auto it = at->find(s.key);
      if (it == at->end()) return nullptr;
      at = &*it;
    }
  }
  return at;
}

void set_at(Json& root, const std::vector<PathStep>& path, Json value, const std::string& what) {
  Json* at = &root;
  for (const PathStep& s : path) {
    if (s.index >= 0) {
      if (!at->is_array() || s.index >= static_cast<int>(at->size()))
        throw InputError(what + ": index [" + std::to_string(s.index) + "] does not exist in the spec");
      at = &(*at)[s.index];
    } else {
      if (at->is_null()) *at = Json::object();
      if (!at->is_object()) throw InputError(what + ": '" + s.key + "' is inside a value that is not an object");
      at = &(*at)[s.key];
    }
  }
  *at = std::move(value);
}

void merge_patch(Json& target, const Json& patch) {
  if (!patch.is_object()) {
    target = patch;
    return;
  }
  if (!target.is_object()) target = Json::object();
  for (const auto& [key, value] : patch.items()) {
    if (value.is_null()) target.erase(key);
    else merge_patch(target[key], value);
  }
}

std::string suggestion(const std::string& word, const std::set<std::string>& known) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& k : known) {
    const std::size_t d = edit_distance(word, k);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return best.empty() ? "" : "did you mean '" + best + "'?";
}

std::string ErrorNamer::name(const std::string& path) const {
  if (prefix_.empty()) return path;
  if (base_ && point_ && !path.empty()) {
    try {
      const std::vector<PathStep> steps = parse_path(path, "");
      const Json* in_base = find_at(*base_, steps);
      const Json* in_point = find_at(*point_, steps);
      if (in_base && in_point && *in_base == *in_point) return path;
    } catch (const InputError&) {
      // A key that cannot be addressed by a path (it contains '.' or '['): name it from the sweep.
    }
  }
  return path.empty() ? prefix_ : prefix_ + "." + path;
}

void ErrorNamer::fail(const std::string& path, const std::string& message) const {
  const std::string where = name(path);
  throw InputError(where.empty() ? message : where + ": " + message);
}

ObjectReader::ObjectReader(const Json& value, std::string path, const ErrorNamer& namer)
    : value_(value), path_(std::move(path)), namer_(namer) {
  if (!value_.is_object()) namer_.fail(path_, "expected a JSON object, got " + type_name(value_));
}

void ObjectReader::fail(const std::string& key, const std::string& message) const { namer_.fail(path_of(key), message); }

bool ObjectReader::has(const std::string& key) const {
  const auto it = value_.find(key);
  return it != value_.end() && !it->is_null();
}

const Json* ObjectReader::take(const std::string& key) {
  taken_.insert(key);
  const auto it = value_.find(key);
  if (it == value_.end() || it->is_null()) return nullptr;
  return &*it;
}

double ObjectReader::number(const std::string& key, double fallback, double lo, double hi) {
  const std::optional<double> v = optional_number(key, lo, hi);
  return v ? *v : fallback;
}

std::optional<double> ObjectReader::optional_number(const std::string& key, double lo, double hi) {
  const Json* v = take(key);
  if (!v) return std::nullopt;
  if (!v->is_number()) fail(key, "expected a number, got " + type_name(*v));
  const double d = v->get<double>();
  if (!(d >= lo && d <= hi)) {
    std::string range = std::isinf(hi) ? ">= " + format_number(lo) : "in [" + format_number(lo) + ", " + format_number(hi) + "]";
    fail(key, "expected a number " + range + ", got " + show(*v));
  }
  return d;
}

long long ObjectReader::integer(const std::string& key, long long fallback, long long lo, long long hi) {
  const Json* v = take(key);
  if (!v) return fallback;
  if (!v->is_number_integer()) fail(key, "expected an integer, got " + type_name(*v));
  const long long i = v->get<long long>();
  if (i < lo || i > hi)
    fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + show(*v));
  return i;
}

bool ObjectReader::boolean(const std::string& key, bool fallback) {
  const Json* v = take(key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, "expected true or false, got " + show(*v));
  return v->get<bool>();
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback) {
  const Json* v = take(key);
  if (!v) return fallback;
  if (!v->is_string()) fail(key, "expected a string, got " + type_name(*v));
  return v->get<std::string>();
}

std::string ObjectReader::required_string(const std::string& key) {
  if (!has(key)) {
    taken_.insert(key);
    fail(key, "missing (expected a string)");
  }
  return string(key, "");
}

std::string ObjectReader::choice(const std::string& key, const std::string& fallback,
                                 const std::vector<std::string>& allowed) {
  const Json* v = take(key);
  if (!v) return fallback;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (!v->is_string() || std::find(allowed.begin(), allowed.end(), v->get<std::string>()) == allowed.end())
    fail(key, "expected one of " + list + ", got " + show(*v));
  return v->get<std::string>();
}

std::vector<int> ObjectReader::positive_integers(const std::string& key, int count, const std::vector<int>& fallback) {
  const Json* v = take(key);
  if (!v) return fallback;
  const std::string expected = "expected " + std::to_string(count) + " positive integers";
  auto positive = [](const Json& e) { return e.is_number_integer() && e.get<long long>() >= 1 && e.get<long long>() <= 1000000; };
  if (positive(*v)) return std::vector<int>(count, v->get<int>());
  if (!v->is_array() || static_cast<int>(v->size()) != count || !std::all_of(v->begin(), v->end(), positive))
    fail(key, expected + ", got " + show(*v));
  std::vector<int> out;
  for (const auto& e : *v) out.push_back(e.get<int>());
  return out;
}

std::vector<double> ObjectReader::numbers(const std::string& key, int count, const std::vector<double>& fallback) {
  const Json* v = take(key);
  if (!v) return fallback;
  if (!v->is_array() || static_cast<int>(v->size()) != count ||
      !std::all_of(v->begin(), v->end(), [](const Json& e) { return e.is_number() && std::isfinite(e.get<double>()); }))
    fail(key, "expected " + std::to_string(count) + " numbers, got " + show(*v));
  std::vector<double> out;
  for (const auto& e : *v) out.push_back(e.get<double>());
  return out;
}

void ObjectReader::object(const std::string& key, const std::function<void(ObjectReader&)>& read) {
  const Json* v = take(key);
  ObjectReader inner(v ? *v : empty_object(), path_of(key), namer_);
  read(inner);
  inner.finish();
}

void ObjectReader::finish() const {
  for (const auto& [key, value] : value_.items()) {
    if (taken_.count(key)) continue;
    std::string known;
    for (const auto& k : taken_) known += (known.empty() ? "" : ", ") + k;
    const std::string hint = suggestion(key, taken_);
    namer_.fail(path_of(key), "unknown key" + (hint.empty() ? "" : " (" + hint + ")") + " (known here: " + known + ")");
  }
}

}  // namespace hexshape::experiments
