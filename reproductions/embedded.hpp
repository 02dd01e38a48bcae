#pragma once
// The data the reproductions read, compiled into the binary so `hexshape reproduce` works from
// any folder: the paper's published numbers (reproductions/paper/*.json), the known failures,
// and the experiment files each reproduction runs (experiments/*.json).
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <string_view>

namespace hexshape::reproductions {

// Relative path ("reproductions/paper/table3.json") -> text.
const std::map<std::string, std::string_view>& embedded_files();

// Parsed; throws std::logic_error for a path that was not embedded (a build mistake).
nlohmann::json embedded_json(const std::string& path);
// reproductions/paper/<name>.json
nlohmann::json paper_data(const std::string& name);
// experiments/<name>.json
nlohmann::json experiment_file(const std::string& name);
// The run of reproductions/paper/peers.json with this id; throws std::logic_error if there is none.
nlohmann::json peer_run(const std::string& id);

}  // namespace hexshape::reproductions
