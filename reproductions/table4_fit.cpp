#include "reproductions/table4_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace hexshape::reproductions {

double Fit::at(double n) const { return valid ? c * std::pow(n, a) : std::nan(""); }

Fit fit_power_law(const std::vector<std::pair<double, double>>& n_and_time) {
  Fit f;
  std::vector<std::pair<double, double>> logs;
  for (const auto& [n, t] : n_and_time)
    if (n > 0 && t > 0) logs.emplace_back(std::log(n), std::log(t));
  f.points = static_cast<int>(logs.size());
  if (logs.size() < 2) return f;
  double mx = 0, my = 0;
  for (const auto& [x, y] : logs) {
    mx += x;
    my += y;
  }
  mx /= logs.size();
  my /= logs.size();
  double sxx = 0, sxy = 0;
  for (const auto& [x, y] : logs) {
    sxx += (x - mx) * (x - mx);
    sxy += (x - mx) * (y - my);
  }
  if (sxx <= 0) return f;
  f.a = sxy / sxx;
  f.c = std::exp(my - f.a * mx);
  f.valid = true;
  return f;
}

std::vector<AmplitudeScore> score_amplitudes(const std::map<double, std::map<int, CullCounts>>& counts,
                                             const std::map<int, CullCounts>& paper) {
  std::vector<AmplitudeScore> scores;
  for (const auto& [amplitude, by_hexes] : counts) {
    AmplitudeScore s;
    s.amplitude = amplitude;
    for (const auto& [hexes, c] : by_hexes) {
      const auto it = paper.find(hexes);
      if (it == paper.end()) continue;
      const long dk = std::abs(c.kept - it->second.kept), df = std::abs(c.free - it->second.free);
      s.kept_error += dk;
      s.free_error += df;
      s.worst_relative = std::max({s.worst_relative, static_cast<double>(dk) / std::max(it->second.kept, 1),
                                   static_cast<double>(df) / std::max(it->second.free, 1)});
    }
    scores.push_back(s);
  }
  return scores;
}

int best_amplitude(const std::vector<AmplitudeScore>& scores) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(scores.size()); ++i)
    if (best < 0 || scores[i].worst_relative < scores[best].worst_relative ||
        (scores[i].worst_relative == scores[best].worst_relative && scores[i].total() < scores[best].total()))
      best = i;
  return best;
}

}  // namespace hexshape::reproductions
