#include "hil/report/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace hil::harness {

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0;
  for (double x : v) s += x - v.front();
  return v.front() + s / static_cast<double>(v.size());
}

double sample_sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double mean = mean_of(v);
  double sq = 0;
  for (double x : v) sq += (x - mean) * (x - mean);
  return std::sqrt(sq / static_cast<double>(v.size() - 1));
}

double rms_of(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double sq = 0;
  for (double x : v) sq += x * x;
  return std::sqrt(sq / static_cast<double>(v.size()));
}

Statistics statistics_of(const std::vector<double>& v) {
  Statistics s;
  s.n = v.size();
  if (v.empty()) return s;
  s.me = mean_of(v);
  s.max = *std::max_element(v.begin(), v.end());
  s.sd = sample_sd_of(v);
  return s;
}

Proportion wilson_interval(size_t successes, size_t trials, double z) {
  Proportion p;
  p.successes = successes;
  p.trials = trials;
  if (trials == 0) {
    p.high = 1;
    return p;
  }
  const double n = static_cast<double>(trials), share = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (share + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(share * (1 - share) / n + z2 / (4 * n * n));
  p.share = share;
  // At 0 and n the interval ends exactly at 0 and 1 (the formula gives them up to rounding).
  p.low = successes == 0 ? 0.0 : std::max(0.0, centre - half);
  p.high = successes == trials ? 1.0 : std::min(1.0, centre + half);
  return p;
}

}  // namespace hil::harness
