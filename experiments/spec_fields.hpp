#pragma once
// Reading the fields of a JSON experiment spec so that every error is one line naming the JSON
// path it is about, e.g. "grid: expected a positive integer" or
// "configuration.nodes[3]: expected [x, y]". Errors are hexshape::InputError.
//
// SpecObject reads one JSON object: each accessor marks its key as known, and finish() rejects
// any key that was never asked for, so misspelt keys are errors rather than silently ignored.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace hexshape::experiments {

// "a" + "b" -> "a.b"; "" + "b" -> "b".
std::string child_path(const std::string& parent, const std::string& key);
// "a" + 3 -> "a[3]".
std::string index_path(const std::string& parent, std::size_t index);
// Throws InputError("<path>: <message>"); `path` empty means the spec itself.
[[noreturn]] void spec_error(const std::string& path, const std::string& message);

double spec_number(const nlohmann::json& value, const std::string& path);
int spec_positive_int(const nlohmann::json& value, const std::string& path);
std::uint64_t spec_seed(const nlohmann::json& value, const std::string& path);
std::string spec_string(const nlohmann::json& value, const std::string& path);
// An array of exactly `count` numbers (count < 0: any non-empty length).
std::vector<double> spec_numbers(const nlohmann::json& value, const std::string& path, int count,
                                 const std::string& shape);
// A non-empty array of strings.
std::vector<std::string> spec_strings(const nlohmann::json& value, const std::string& path);

class SpecObject {
 public:
  SpecObject(const nlohmann::json& object, std::string path);

  // The value under `key`, or nullptr when absent; marks the key as known.
  const nlohmann::json* find(const std::string& key);
  const nlohmann::json& require(const std::string& key);
  // Marks a key as known without reading it (free-form annotations).
  void allow(const std::string& key);
  std::string path_of(const std::string& key) const { return child_path(path_, key); }

  double number(const std::string& key, double fallback);
  int positive_int(const std::string& key, int fallback);
  std::uint64_t seed(const std::string& key, std::uint64_t fallback);
  std::string string(const std::string& key, const std::string& fallback);

  // Throws for the first key that was never asked for, listing the known ones.
  void finish() const;

 private:
  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string> known_;
};

}  // namespace hexshape::experiments
