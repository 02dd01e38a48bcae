#include "metrics/registry.hpp"

#include "mesh/error.hpp"

namespace hexshape::metrics {
namespace {

Registry<MetricFactory>& registry() {
  static Registry<MetricFactory> r(
      "metric", {
                    {"condition", "condition number squared, (kappa/n)^2: the paper's metric", make_condition_number},
                    {"inverse-condition", "condition number kappa/n (quality n/kappa)", make_inverse_condition},
                    {"mean-ratio", "mean ratio |T|^2 / (n det(T)^(2/n))", make_mean_ratio},
                    {"modified-winslow", "modified Winslow det(T)^(2/n) |T^-1|^2 / n", make_modified_winslow},
                    {"scaled-jacobian",
                     "inverse corner scaled Jacobian |T e1| |T e2| |T e3| / det T: maximizes the min SJ", make_scaled_jacobian_metric},
                });
  return r;
}

}  // namespace

void register_metric(const std::string& name, std::string description, MetricFactory factory) {
  registry().add(name, std::move(description), std::move(factory));
}

void register_metric(const std::string& name, MetricFactory factory) {
  std::string formula = factory ? std::string(factory()->formula()) : std::string();
  register_metric(name, std::move(formula), std::move(factory));
}

std::unique_ptr<ShapeMetric> make_metric(const std::string& name) {
  // Registry::get would also accept "name:..." for a family; metrics have no families.
  const auto entry = registry().find(name);
  if (!entry || entry->name != name) {
    std::string known;
    for (const auto& n : registry().names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("unknown metric '" + name + "' (known: " + known + ")");
  }
  return entry->value();
}

bool has_metric(const std::string& name) {
  const auto entry = registry().find(name);
  return entry && entry->name == name;
}

std::vector<std::string> metric_names() { return registry().names(); }

std::vector<MetricEntry> metric_entries() { return registry().entries(); }

double default_floor(const std::string& name, double p) { return make_metric(name)->default_floor(p).value_or(0.0); }

}  // namespace hexshape::metrics
