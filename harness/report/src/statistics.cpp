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

}  // namespace hil::harness
