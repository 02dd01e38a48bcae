#pragma once
// A shape metric maps one corner matrix T (3x3 for a hex corner, 2x2 for a quad corner, columns
// = the corner's edge vectors, paper Table I) to a distortion mu(T) >= 1 that equals 1 exactly
// when T is a scaled rotation and is +infinity when det T <= 0, with its analytic gradient
// d mu / d T. That is all a metric is (Mesquite's target metric): floors, powers, the sum over an
// element's corners and the chain rule to node coordinates are the element objective's
// (element_objective.hpp); statistics for reports are quality.hpp's. Implement a new metric as a
// kernel (see kernel_metric.hpp).
#include "metrics/corner_algebra.hpp"

#include <Eigen/Core>

#include <optional>
#include <string_view>

namespace hexshape::metrics {

class ShapeMetric {
 public:
  virtual ~ShapeMetric() = default;
  virtual std::string_view name() const = 0;
  // One line, e.g. "mu = (|T| |T^-1| / 3)^2" (for reports and --help).
  virtual std::string_view formula() const = 0;
  // The floor on mu an objective uses by default for the target p on the element condition
  // (kappa/n <= p), or none when mu is on another scale than kappa/n. The condition metric
  // declares p^2, the paper's floor on (kappa/n)^2.
  virtual std::optional<double> default_floor(double p) const = 0;

  // One corner; dmu_dT (when given) receives d mu / dT. +infinity when det T <= 0.
  virtual double corner(const Eigen::Matrix3d& T, Eigen::Matrix3d* dmu_dT) const = 0;
  virtual double corner(const Eigen::Matrix2d& T, Eigen::Matrix2d* dmu_dT) const = 0;

  // The eight corners of a hex at once, corner k on lane k, from their terms (corner_algebra.hpp;
  // the caller has checked tau > 0 on every lane). dmu_dT (when given) receives d mu_k / dT_k.
  // This is the optimizers' hot loop.
  virtual Lanes hex_corners(const CornerTerms<Lanes>& t, M3<Lanes>* dmu_dT) const = 0;
};

}  // namespace hexshape::metrics
