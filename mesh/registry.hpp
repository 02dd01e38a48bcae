#pragma once
// One registry of named things (metrics, optimizers, experiment types, file formats,
// reproductions): each entry has a name, a one-line description for help texts and docs, and a
// value (usually a factory). Entries are kept in name order, so help texts, README tables and
// property tests that iterate over a registry see them the same way every time.
//
// A name ending in ':' is a family: "nlopt:" matches "nlopt:LD_LBFGS" and any other name that
// starts with it. Lookups are thread-safe; entries are never removed.
#include "mesh/error.hpp"

#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexshape {

template <class T>
class Registry {
 public:
  struct Entry {
    std::string name;
    std::string description;
    T value;
  };

  // `kind` names the thing in error messages ("metric", "optimizer", ...).
  explicit Registry(std::string kind) : kind_(std::move(kind)) {}
  Registry(std::string kind, std::vector<Entry> entries) : kind_(std::move(kind)) {
    for (auto& e : entries) add(std::move(e.name), std::move(e.description), std::move(e.value));
  }

  // Throws std::invalid_argument when the name is taken (a programming error, not user input).
  void add(std::string name, std::string description, T value) {
    std::lock_guard lock(mutex_);
    if (name.empty()) throw std::invalid_argument(kind_ + " registry: empty name");
    const std::string key = name;
    if (!entries_.emplace(key, Entry{std::move(name), std::move(description), std::move(value)}).second)
      throw std::invalid_argument(kind_ + " '" + key + "' is already registered");
  }

  // The entry for `name` (exact, else its family "prefix:"), or nullopt.
  std::optional<Entry> find(const std::string& name) const {
    std::lock_guard lock(mutex_);
    if (const Entry* e = lookup(name)) return *e;
    return std::nullopt;
  }
  bool contains(const std::string& name) const { return find(name).has_value(); }

  // Throws InputError "unknown <kind> '<name>' (known: a, b, ...)" when `name` is unknown.
  Entry get(const std::string& name) const {
    std::lock_guard lock(mutex_);
    if (const Entry* e = lookup(name)) return *e;
    throw InputError("unknown " + kind_ + " '" + name + "' (known: " + known_list() + ")");
  }

  std::vector<Entry> entries() const {
    std::lock_guard lock(mutex_);
    std::vector<Entry> out;
    for (const auto& [_, e] : entries_) out.push_back(e);
    return out;
  }
  std::vector<std::string> names() const {
    std::lock_guard lock(mutex_);
    std::vector<std::string> out;
    for (const auto& [n, _] : entries_) out.push_back(n);
    return out;
  }
  const std::string& kind() const { return kind_; }

 private:
  const Entry* lookup(const std::string& name) const {
    if (const auto it = entries_.find(name); it != entries_.end()) return &it->second;
    const auto colon = name.find(':');
    if (colon != std::string::npos)
      if (const auto it = entries_.find(name.substr(0, colon + 1)); it != entries_.end()) return &it->second;
    return nullptr;
  }
  std::string known_list() const {
    std::string known;
    for (const auto& [n, _] : entries_) known += (known.empty() ? "" : ", ") + n + (n.back() == ':' ? "<NAME>" : "");
    return known;
  }

  std::string kind_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

}  // namespace hexshape
