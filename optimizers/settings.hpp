#pragma once
// Reads an optimizer's settings object: each key is taken once with its type and range checked,
// and finish() rejects any key that was not taken, so a typo is an error, never a silent default.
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
  static std::string fmt(double v) {
    std::string s = std::to_string(v);
    return s;
  }

  const nlohmann::json& settings_;
  std::string owner_;
  std::set<std::string> taken_;
};

}  // namespace hexshape::optimizers
