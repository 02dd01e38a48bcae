// libFuzzer target: the experiment-spec parser (experiments::parse_experiment) on arbitrary
// bytes that are valid JSON. A rejected spec must come as one InputError line naming a JSON
// path; any other exception, a crash or a sanitizer report is a finding, and so is an accepted
// spec whose name is not a plain name (it becomes the results folder). Bytes that are not JSON
// are skipped: the JSON syntax belongs to nlohmann_json, not to us.
#include "experiments/convexity.hpp"
#include "experiments/file_name.hpp"
#include "experiments/level_sets.hpp"
#include "experiments/spec.hpp"
#include "mesh/error.hpp"

#include <any>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using hexshape::experiments::Json;
  const Json spec = Json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (spec.is_discarded()) return 0;
  try {
    namespace ex = hexshape::experiments;
    const ex::ExperimentSpec parsed = ex::parse_experiment(spec, "/nonexistent/fuzz", "fuzz");
    std::string stem;  // a study's own output stem
    if (const auto* s = std::any_cast<ex::LevelSetSpec>(&parsed.study)) stem = s->name;
    if (const auto* s = std::any_cast<ex::ConvexitySpec>(&parsed.study)) stem = s->name;
    if (const auto* s = std::any_cast<ex::SegmentSpec>(&parsed.study)) stem = s->name;
    if (!ex::why_not_plain_name(parsed.name).empty() || (parsed.study.has_value() && !ex::why_not_plain_name(stem).empty())) {
      std::fprintf(stderr, "fuzz check failed: accepted a name that is not plain\n");
      std::abort();
    }
  } catch (const hexshape::InputError& e) {
    if (std::strchr(e.what(), '\n') != nullptr || e.what()[0] == '\0') {
      std::fprintf(stderr, "fuzz check failed: error message empty or on several lines: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
