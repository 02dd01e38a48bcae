#pragma once
// Condition statistics of one hex, computed from the corner terms an evaluation already has (so
// at little extra cost): worst-corner and RMS-corner kappa/3 and the minimum scaled Jacobian
// (definitions as in quality.hpp; +infinity conditions when tangled). For reports and monitors,
// not part of any metric.
#include "metrics/corner_algebra.hpp"

namespace hexshape::metrics {

struct CellStats {
  double worst_condition = 0;
  double rms_condition = 0;
  double min_scaled_jacobian = 0;
};

// Worst-corner and RMS-corner kappa/3 (kappa/3 = sqrt(a b) / (3 tau)) and the minimum scaled
// Jacobian tau / (|e1| |e2| |e3|) of the eight corners.
HEXSHAPE_INLINE CellStats cell_stats(const CornerTerms<Lanes>& t) {
  CellStats s;
  // Plain loops over the lanes: GCC 12 warns spuriously on Eigen's AVX-512 sqrt and reductions.
  const Lanes squared = dot(t.T.c[0], t.T.c[0]) * dot(t.T.c[1], t.T.c[1]) * dot(t.T.c[2], t.T.c[2]);
  Lanes lengths;
  for (int k = 0; k < 8; ++k) lengths[k] = std::sqrt(squared[k]);
  const Lanes sj = (lengths > 0.0).select(t.tau / lengths, Lanes::Zero());
  double min_sj = sj[0];
  for (int k = 1; k < 8; ++k) min_sj = std::min(min_sj, sj[k]);
  s.min_scaled_jacobian = std::clamp(min_sj, -1.0, 1.0);
  if (!(t.tau > 0.0).all()) {
    s.worst_condition = s.rms_condition = std::numeric_limits<double>::infinity();
    return s;
  }
  const Lanes kappa2 = t.a * t.b / (t.tau * t.tau);  // (kappa/3)^2 times 9
  double max_k2 = kappa2[0], sum_k2 = kappa2[0];
  for (int k = 1; k < 8; ++k) {
    max_k2 = std::max(max_k2, kappa2[k]);
    sum_k2 += kappa2[k];
  }
  s.worst_condition = std::sqrt(max_k2) / 3.0;
  s.rms_condition = std::sqrt(sum_k2 / 8.0) / 3.0;
  return s;
}

// The same statistics from hex coordinates in structure-of-arrays order (x[8 d + k]).
CellStats hex_stats_soa(const double* x);

}  // namespace hexshape::metrics
