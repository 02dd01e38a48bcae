#pragma once
// Turns a metric kernel into a ShapeMetric. A kernel is a struct with
//
//   static constexpr std::string_view kName, kFormula;
//   template <class S> static S mu3(const CornerTerms<S>& t, M3<S>* dmu_dT);   // hex corner
//   static double mu2(const Eigen::Matrix2d& T, Eigen::Matrix2d* dmu_dT);     // quad corner
//
// and optionally `static double default_floor(double p)` (the objective's floor on mu for the
// target p; without it the metric declares none).
//
// mu3 is written once for S = double and S = Lanes (see corner_algebra.hpp): it may assume
// det T > 0 (other lanes are masked here), must not branch on values, and fills dmu_dT when
// given. mu2 returns +infinity when det T <= 0. Everything else (corner matrices from node
// coordinates, the floor, the chain rule to node coordinates) is written once, in
// element_objective.cpp.
#include "metrics/corner_algebra.hpp"
#include "metrics/shape_metric.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace hexshape::metrics {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The cofactor matrix of T: column j is d det(T) / d (column j of T).
inline Eigen::Matrix3d cofactor(const Eigen::Matrix3d& T) {
  Eigen::Matrix3d C;
  C.col(0) = T.col(1).cross(T.col(2));
  C.col(1) = T.col(2).cross(T.col(0));
  C.col(2) = T.col(0).cross(T.col(1));
  return C;
}
inline Eigen::Matrix2d cofactor(const Eigen::Matrix2d& T) {
  Eigen::Matrix2d C;
  C << T(1, 1), -T(1, 0), -T(0, 1), T(0, 0);
  return C;
}

template <class Kernel>
class KernelMetric final : public ShapeMetric {
 public:
  std::string_view name() const override { return Kernel::kName; }
  std::string_view formula() const override { return Kernel::kFormula; }
  std::optional<double> default_floor(double p) const override {
    if constexpr (requires { Kernel::default_floor(p); }) return Kernel::default_floor(p);
    else return std::nullopt;
  }

  double corner(const Eigen::Matrix3d& T, Eigen::Matrix3d* g) const override {
    M3<double> m;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) m.c[j][i] = T(i, j);
    const CornerTerms<double> t = corner_terms(m);
    if (!(t.tau > 0.0)) return kInfinity;
    M3<double> d;
    const double mu = Kernel::template mu3<double>(t, g ? &d : nullptr);
    if (g)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) (*g)(i, j) = d.c[j][i];
    return mu;
  }
  double corner(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) const override { return Kernel::mu2(T, g); }

  Lanes hex_corners(const CornerTerms<Lanes>& t, M3<Lanes>* g) const override {
    return Kernel::template mu3<Lanes>(t, g);
  }
};

}  // namespace hexshape::metrics
