#pragma once
// Strict reading of experiment JSON: every key is taken once with its type and range checked,
// finish() rejects keys nobody took (with a "did you mean" hint), and every error is one line
// naming the JSON path ("sweep[2].mesh.cells: expected 3 positive integers"), so a typo is an
// error and never a silent default.
//
// Paths are dot-separated keys with [i] for array elements: "mesh.perturb.seed",
// "sweep.product[1].values[0]". Keys that contain '.' or '[' cannot be addressed.
#include "mesh/error.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace hexshape::experiments {

using Json = nlohmann::json;

// One step of a path: an object key or an array index.
struct PathStep {
  std::string key;
  int index = -1;  // >= 0 for an array element
};

// "a.b[2].c" -> {a, b, [2], c}. Throws InputError naming `what` on a malformed path.
std::vector<PathStep> parse_path(const std::string& path, const std::string& what);
std::string join_path(const std::string& parent, const std::string& key);
std::string index_path(const std::string& parent, int index);

// The value at `path`, or nullptr when some step is missing.
const Json* find_at(const Json& root, const std::vector<PathStep>& path);
// Sets the value at `path`, creating objects on the way; an array index must exist.
void set_at(Json& root, const std::vector<PathStep>& path, Json value, const std::string& what);

// RFC 7386 merge patch: objects merge key by key, null removes a key, anything else replaces.
void merge_patch(Json& target, const Json& patch);

// "did you mean 'problem'?" when some known name is within a small edit distance, else "".
std::string suggestion(const std::string& word, const std::set<std::string>& known);

// Decides how an error at a path is reported. Inside a sweep point, a value that the point
// changed (or added) is named from the sweep, e.g. "sweep[2].mesh.cells"; a value inherited
// unchanged from the base spec is named by its plain path, so a typo in the base is reported
// once where it is.
class ErrorNamer {
 public:
  ErrorNamer() = default;
  ErrorNamer(std::string sweep_prefix, const Json* base, const Json* point)
      : prefix_(std::move(sweep_prefix)), base_(base), point_(point) {}
  std::string name(const std::string& path) const;
  [[noreturn]] void fail(const std::string& path, const std::string& message) const;

 private:
  std::string prefix_;
  const Json* base_ = nullptr;
  const Json* point_ = nullptr;
};

class ObjectReader {
 public:
  // Throws "<path>: expected a JSON object" when `value` is not an object.
  ObjectReader(const Json& value, std::string path, const ErrorNamer& namer);

  const std::string& path() const { return path_; }
  std::string path_of(const std::string& key) const { return join_path(path_, key); }
  const ErrorNamer& namer() const { return namer_; }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  bool has(const std::string& key) const;
  // Marks the key as known and returns its value (nullptr when absent or null).
  const Json* take(const std::string& key);

  double number(const std::string& key, double fallback, double lo, double hi);
  std::optional<double> optional_number(const std::string& key, double lo, double hi);
  long long integer(const std::string& key, long long fallback, long long lo, long long hi);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::string required_string(const std::string& key);
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed);
  // An array of `count` positive integers, or one positive integer standing for all of them.
  std::vector<int> positive_integers(const std::string& key, int count, const std::vector<int>& fallback);
  // An array of `count` finite numbers.
  std::vector<double> numbers(const std::string& key, int count, const std::vector<double>& fallback);
  // A nested object, read by `read`; absent or null gives an empty object to `read`.
  void object(const std::string& key, const std::function<void(ObjectReader&)>& read);

  // Every key not taken is an error: "<path>.<key>: unknown key (known: ...)".
  void finish() const;

 private:
  const Json& value_;
  std::string path_;
  ErrorNamer namer_;
  std::set<std::string> taken_;
};

std::string format_number(double v);

}  // namespace hexshape::experiments
