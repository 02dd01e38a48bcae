#include "reproductions/embedded.hpp"

#include <stdexcept>

namespace hexshape::reproductions {

nlohmann::json embedded_json(const std::string& path) {
  const auto& files = embedded_files();
  const auto it = files.find(path);
  if (it == files.end()) throw std::logic_error("reproductions: '" + path + "' is not embedded (see reproductions/CMakeLists.txt)");
  return nlohmann::json::parse(it->second);
}

nlohmann::json paper_data(const std::string& name) { return embedded_json("reproductions/paper/" + name + ".json"); }

nlohmann::json experiment_file(const std::string& name) { return embedded_json("experiments/" + name + ".json"); }

}  // namespace hexshape::reproductions
