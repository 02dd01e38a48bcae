#pragma once
// Shape metrics by name. The built-in ones are listed in registry.cpp; a program or test can add
// its own at run time with register_metric, and every optimizer, experiment and comparison then
// finds it by name like the others.
#include "mesh/registry.hpp"
#include "metrics/shape_metric.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hexshape::metrics {

using MetricFactory = std::function<std::unique_ptr<ShapeMetric>()>;
using MetricEntry = Registry<MetricFactory>::Entry;

// Throws std::invalid_argument when the name is taken. Without a description the metric's
// formula describes it.
void register_metric(const std::string& name, std::string description, MetricFactory factory);
void register_metric(const std::string& name, MetricFactory factory);
// Throws InputError naming the known metrics when `name` is unknown.
std::unique_ptr<ShapeMetric> make_metric(const std::string& name);
bool has_metric(const std::string& name);
std::vector<std::string> metric_names();
// Name, one-line description and factory of every metric, in name order (help texts, docs).
std::vector<MetricEntry> metric_entries();

// The floor on mu that metric `name` declares for target p (ShapeMetric::default_floor), 0
// when it declares none.
double default_floor(const std::string& name, double p);

// The built-in metrics (one source file each).
std::unique_ptr<ShapeMetric> make_condition_number();
std::unique_ptr<ShapeMetric> make_mean_ratio();
std::unique_ptr<ShapeMetric> make_modified_winslow();
std::unique_ptr<ShapeMetric> make_inverse_condition();
std::unique_ptr<ShapeMetric> make_scaled_jacobian_metric();

}  // namespace hexshape::metrics
