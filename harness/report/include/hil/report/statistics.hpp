// The one set of descriptive statistics of the harness (characterisation, campaigns, runs).
#pragma once

#include <cstddef>
#include <vector>

namespace hil::harness {

// Mean, shifted by the first value so that a constant record gives exactly its value; 0 for none.
double mean_of(const std::vector<double>& values);
// Sample standard deviation (n − 1), about mean_of: a constant record gives exactly 0; 0 for fewer than 2.
double sample_sd_of(const std::vector<double>& values);
// Root mean square; 0 for none.
double rms_of(const std::vector<double>& values);

// The paper's statistics of a set of per-trial errors (Tables I–IV): ME = mean, Max, SD.
struct Statistics {
  size_t n = 0;
  double me = 0, max = 0, sd = 0;
};
Statistics statistics_of(const std::vector<double>& values);

// A share of trials with its Wilson score interval (Wilson 1927), which stays inside [0, 1] and keeps its
// coverage for small counts and shares near 0 or 1, where the normal approximation does not.
struct Proportion {
  size_t successes = 0, trials = 0;
  double share = 0, low = 0, high = 0;  // no trials: share 0, interval [0, 1]
};
// z: the normal quantile of the confidence, 1.959963984540054 for 95 %.
Proportion wilson_interval(size_t successes, size_t trials, double z = 1.959963984540054);

}  // namespace hil::harness
