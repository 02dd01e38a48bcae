#include "experiments/file_name.hpp"

#include "mesh/error.hpp"

#include <nlohmann/json.hpp>

namespace hexshape::experiments {

std::string why_not_plain_name(const std::string& name, std::size_t max_length) {
  if (name.empty()) return "expected a non-empty name";
  if (name.find_first_of("/\\") != std::string::npos) return "expected a plain name, not a path (no '/' or '\\')";
  if (name.front() == '.') return "expected a plain name, not starting with '.'";
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return "expected a plain name without control characters";
  }
  if (name.size() > max_length) return "expected a name of at most " + std::to_string(max_length) + " bytes";
  return "";
}

const std::string& check_plain_name(const std::string& name, const std::string& where, std::size_t max_length) {
  const std::string why = why_not_plain_name(name, max_length);
  if (why.empty()) return name;
  const std::string shown = nlohmann::json(name).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  throw InputError((where.empty() ? std::string("name") : where) + ": " + why + " (got " +
                   (shown.size() > 80 ? shown.substr(0, 77) + "..." : shown) + ")");
}

std::filesystem::path file_in(const std::filesystem::path& dir, const std::string& file_name, const std::string& where) {
  return dir / check_plain_name(file_name, where, kMaxFileNameLength);
}

}  // namespace hexshape::experiments
