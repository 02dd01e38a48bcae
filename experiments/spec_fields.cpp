#include "experiments/spec_fields.hpp"

#include "mesh/error.hpp"

#include <cmath>
#include <limits>

namespace hexshape::experiments {

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
  return (parent.empty() ? std::string("spec") : parent) + "[" + std::to_string(index) + "]";
}

void spec_error(const std::string& path, const std::string& message) {
  throw InputError((path.empty() ? std::string("spec") : path) + ": " + message);
}

double spec_number(const nlohmann::json& value, const std::string& path) {
  if (!value.is_number()) spec_error(path, "expected a number");
  const double v = value.get<double>();
  if (!std::isfinite(v)) spec_error(path, "expected a finite number");
  return v;
}

int spec_positive_int(const nlohmann::json& value, const std::string& path) {
  if (value.is_number_unsigned()) {
    const auto v = value.get<std::uint64_t>();
    if (v >= 1 && v <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())) return static_cast<int>(v);
  } else if (value.is_number_integer()) {
    const auto v = value.get<std::int64_t>();
    if (v >= 1 && v <= std::numeric_limits<int>::max()) return static_cast<int>(v);
  }
  spec_error(path, "expected a positive integer");
}

std::uint64_t spec_seed(const nlohmann::json& value, const std::string& path) {
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer() && value.get<std::int64_t>() >= 0) return static_cast<std::uint64_t>(value.get<std::int64_t>());
  spec_error(path, "expected a non-negative integer");
}

std::string spec_string(const nlohmann::json& value, const std::string& path) {
  if (!value.is_string()) spec_error(path, "expected a string");
  return value.get<std::string>();
}

std::vector<double> spec_numbers(const nlohmann::json& value, const std::string& path, int count,
                                 const std::string& shape) {
  if (!value.is_array() || (count >= 0 && static_cast<int>(value.size()) != count) || value.empty())
    spec_error(path, "expected " + shape);
  std::vector<double> v;
  for (std::size_t i = 0; i < value.size(); ++i) v.push_back(spec_number(value[i], index_path(path, i)));
  return v;
}

std::vector<std::string> spec_strings(const nlohmann::json& value, const std::string& path) {
  if (!value.is_array() || value.empty()) spec_error(path, "expected a non-empty array of strings");
  std::vector<std::string> v;
  for (std::size_t i = 0; i < value.size(); ++i) v.push_back(spec_string(value[i], index_path(path, i)));
  return v;
}

SpecObject::SpecObject(const nlohmann::json& object, std::string path) : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) spec_error(path_, "expected a JSON object");
}

const nlohmann::json* SpecObject::find(const std::string& key) {
  known_.insert(key);
  const auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

const nlohmann::json& SpecObject::require(const std::string& key) {
  const nlohmann::json* v = find(key);
  if (!v) spec_error(path_of(key), "missing (required)");
  return *v;
}

void SpecObject::allow(const std::string& key) { known_.insert(key); }

double SpecObject::number(const std::string& key, double fallback) {
  const nlohmann::json* v = find(key);
  return v ? spec_number(*v, path_of(key)) : fallback;
}

int SpecObject::positive_int(const std::string& key, int fallback) {
  const nlohmann::json* v = find(key);
  return v ? spec_positive_int(*v, path_of(key)) : fallback;
}

std::uint64_t SpecObject::seed(const std::string& key, std::uint64_t fallback) {
  const nlohmann::json* v = find(key);
  return v ? spec_seed(*v, path_of(key)) : fallback;
}

std::string SpecObject::string(const std::string& key, const std::string& fallback) {
  const nlohmann::json* v = find(key);
  return v ? spec_string(*v, path_of(key)) : fallback;
}

void SpecObject::finish() const {
  for (const auto& [key, value] : object_.items()) {
    if (known_.count(key)) continue;
    std::string list;
    for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
    spec_error(path_of(key), "unknown key (known: " + list + ")");
  }
}

}  // namespace hexshape::experiments
