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

nlohmann::json peer_run(const std::string& id) {
  const nlohmann::json peers = paper_data("peers");
  for (const auto& run : peers["runs"])
    if (run.value("id", std::string()) == id) return run;
  throw std::logic_error("reproductions/paper/peers.json: runs: no run with id '" + id + "'");
}

}  // namespace hexshape::reproductions
