#pragma once
// Table IV's arithmetic, apart from the runs so it can be tested on made-up numbers: the power-law
// fit of time against nodes and the choice of the perturbation amplitude from the culling counts.
#include <map>
#include <utility>
#include <vector>

namespace hexshape::reproductions {

struct Fit {
  double c = 0, a = 0;
  int points = 0;       // points used (positive N and time)
  bool valid = false;   // at least two distinct N
  double at(double n) const;  // c n^a, NaN when not valid
};

// Least squares on log T = log c + a log N over the points with N > 0 and T > 0.
Fit fit_power_law(const std::vector<std::pair<double, double>>& n_and_time);

// Culling counts at one size: hexes kept, nodes freed.
struct CullCounts {
  int kept = 0, free = 0;
};
struct AmplitudeScore {
  double amplitude = 0;
  long kept_error = 0, free_error = 0;  // sums over the sizes of |ours - paper|
  // max over the sizes and both columns of |ours - paper| / paper
  double worst_relative = 0;
  long total() const { return kept_error + free_error; }
};

// Scores every amplitude of `counts` (amplitude -> hexes -> counts) against the paper's
// (hexes -> counts; sizes the paper does not have are ignored), in increasing amplitude.
std::vector<AmplitudeScore> score_amplitudes(const std::map<double, std::map<int, CullCounts>>& counts,
                                             const std::map<int, CullCounts>& paper);
// The index of the smallest worst relative deviation, so that every size and both columns are
// matched about as well (a sum of counts would be decided by the largest brick); ties go to the
// smaller total, then to the smaller amplitude. -1 for an empty list.
int best_amplitude(const std::vector<AmplitudeScore>& scores);

}  // namespace hexshape::reproductions
