#pragma once
// Reads an optimizer's settings object: each key is taken once with its type and range checked,
// and finish() rejects any key that was not taken, so a typo is an error, never a silent default.
//
// A typed settings struct lists its fields once, in a static `fields(self, visitor)` calling
// visitor.field(key, member, range...); SettingsReader fills the struct from JSON (the member's
// value is the default) and SettingsChecker checks a struct built in code against the same
// ranges, with the same messages ("settings.<key>: ...").
#include "mesh/error.hpp"

#include <nlohmann/json.hpp>

#include <set>
#include <string>

namespace hexshape::optimizers {

class SettingsReader {
 public:
  SettingsReader(const nlohmann::json& settings, std::string owner) : settings_(settings), owner_(std::move(owner)) {
    if (!settings_.is_object()) throw InputError(owner_ + " settings: expected a JSON object");
  }

  double number(const std::string& key, double fallback, double lo, double hi) {
    taken_.insert(key);
    if (!settings_.contains(key)) return fallback;
    const auto& v = settings_[key];
    if (!v.is_number()) throw InputError(path(key) + ": expected a number");
    const double d = v.get<double>();
    if (!(d >= lo && d <= hi))
      throw InputError(path(key) + ": expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(d));
    return d;
  }

  int integer(const std::string& key, int fallback, int lo, int hi) {
    taken_.insert(key);
    if (!settings_.contains(key)) return fallback;
    const auto& v = settings_[key];
    if (!v.is_number_integer()) throw InputError(path(key) + ": expected an integer");
    const long long i = v.get<long long>();
    if (i < lo || i > hi)
      throw InputError(path(key) + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(i);
  }

  std::string choice(const std::string& key, const std::string& fallback, const std::set<std::string>& allowed) {
    taken_.insert(key);
    if (!settings_.contains(key)) return fallback;
    const auto& v = settings_[key];
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    if (!v.is_string() || !allowed.count(v.get<std::string>()))
      throw InputError(path(key) + ": expected one of " + list);
    return v.get<std::string>();
  }

  bool boolean(const std::string& key, bool fallback) {
    taken_.insert(key);
    if (!settings_.contains(key)) return fallback;
    if (!settings_[key].is_boolean()) throw InputError(path(key) + ": expected true or false");
    return settings_[key].get<bool>();
  }

  void field(const std::string& key, double& v, double lo, double hi) { v = number(key, v, lo, hi); }
  void field(const std::string& key, int& v, int lo, int hi) { v = integer(key, v, lo, hi); }
  void field(const std::string& key, bool& v) { v = boolean(key, v); }
  void field(const std::string& key, std::string& v, const std::set<std::string>& allowed) {
    v = choice(key, v, allowed);
  }

  void finish() const {
    for (const auto& [key, value] : settings_.items())
      if (!taken_.count(key)) {
        std::string known;
        for (const auto& k : taken_) known += (known.empty() ? "" : ", ") + k;
        throw InputError(path(key) + ": unknown setting for " + owner_ + " (known: " + known + ")");
      }
  }

 private:
  std::string path(const std::string& key) const { return "settings." + key; }
  static std::string fmt(double v) { return std::to_string(v); }
  friend class SettingsChecker;

  const nlohmann::json& settings_;
  std::string owner_;
  std::set<std::string> taken_;
};

// Checks the fields of a settings struct against their ranges; the first violation is kept.
class SettingsChecker {
 public:
  void field(const std::string& key, const double& v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      fail("settings." + key + ": expected a number in [" + SettingsReader::fmt(lo) + ", " + SettingsReader::fmt(hi) +
           "], got " + SettingsReader::fmt(v));
  }
  void field(const std::string& key, const int& v, int lo, int hi) {
    if (v < lo || v > hi)
      fail("settings." + key + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  void field(const std::string&, const bool&) {}
  void field(const std::string& key, const std::string& v, const std::set<std::string>& allowed) {
    if (allowed.count(v)) return;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail("settings." + key + ": expected one of " + list);
  }

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  void fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
  }
  std::string error_;
};

// True when every field of `s` is in its range; otherwise the first violation goes to *why.
template <class S>
bool check_fields(const S& s, std::string* why) {
  SettingsChecker checker;
  S::fields(s, checker);
  if (!checker.ok() && why) *why = checker.error();
  return checker.ok();
}

// Reads `settings` into a copy of `defaults` and checks it (S::IsValid); throws InputError.
template <class S>
S parse_settings(const nlohmann::json& settings, const std::string& owner, S defaults = S{}) {
  SettingsReader reader(settings, owner);
  S::fields(defaults, reader);
  reader.finish();
  std::string why;
  if (!defaults.IsValid(&why)) throw InputError(why);
  return defaults;
}

}  // namespace hexshape::optimizers
