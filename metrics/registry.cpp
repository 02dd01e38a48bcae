#include "metrics/registry.hpp"

#include "mesh/error.hpp"

#include <map>
#include <mutex>
#include <stdexcept>

namespace hexshape::metrics {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, MetricFactory> factories{
      {"condition", make_condition_number},
      {"mean-ratio", make_mean_ratio},
      {"modified-winslow", make_modified_winslow},
      {"inverse-condition", make_inverse_condition},
      {"scaled-jacobian", make_scaled_jacobian_metric},
  };
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_metric(const std::string& name, MetricFactory factory) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  if (!r.factories.emplace(name, std::move(factory)).second)
    throw std::invalid_argument("metric '" + name + "' is already registered");
}

std::unique_ptr<ShapeMetric> make_metric(const std::string& name) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  const auto it = r.factories.find(name);
  if (it == r.factories.end()) {
    std::string known;
    for (const auto& [n, f] : r.factories) known += (known.empty() ? "" : ", ") + n;
    throw InputError("unknown metric '" + name + "' (known: " + known + ")");
  }
  return it->second();
}

bool has_metric(const std::string& name) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  return r.factories.count(name) != 0;
}

std::vector<std::string> metric_names() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, f] : r.factories) names.push_back(n);
  return names;
}

}  // namespace hexshape::metrics
