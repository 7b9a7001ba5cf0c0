#include "hil/reconstruction/sample_interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::reconstruction {
namespace {

// Knot slopes of the not-a-knot cubic spline (third derivative continuous across the second and the
// second-to-last knot), from the tridiagonal system in slopes; solved by the Thomas algorithm. The
// system's bands and the divided differences are recomputed from the knots where they are needed (the
// same operations on the same operands: the same bits) instead of stored, so that a long record's
// spline needs two arrays beside its knots, not seven.
std::vector<Eigen::Vector3d> not_a_knot_slopes(const std::vector<double>& x, const std::vector<Eigen::Vector3d>& y) {
  const std::size_t n = x.size();
  const auto h = [&](std::size_t i) { return x[i + 1] - x[i]; };
  const auto delta = [&](std::size_t i) -> Eigen::Vector3d { return (y[i + 1] - y[i]) / h(i); };
  const double end_sum = h(n - 2) + h(n - 3);
  // Sub- and super-diagonal of row i (rows 0 and n − 1 are the not-a-knot conditions).
  const auto lower = [&](std::size_t i) { return i + 1 == n ? end_sum : h(i); };
  const auto upper = [&](std::size_t i) { return i == 0 ? h(0) + h(1) : h(i - 1); };
  std::vector<double> diag(n, 0.0);
  std::vector<Eigen::Vector3d> slope(n, Eigen::Vector3d::Zero());  // the right-hand side, then the solution
  diag[0] = h(1);
  slope[0] = ((h(0) + 2.0 * upper(0)) * h(1) * delta(0) + h(0) * h(0) * delta(1)) / upper(0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    diag[i] = 2.0 * (h(i - 1) + h(i));
    slope[i] = 3.0 * (h(i) * delta(i - 1) + h(i - 1) * delta(i));
  }
  diag[n - 1] = h(n - 3);
  slope[n - 1] = (h(n - 2) * h(n - 2) * delta(n - 3) + (2.0 * end_sum + h(n - 2)) * h(n - 3) * delta(n - 2)) / end_sum;
  // Forward elimination, back substitution.
  for (std::size_t i = 1; i < n; ++i) {
    const double m = lower(i) / diag[i - 1];
    diag[i] -= m * upper(i - 1);
    slope[i] -= m * slope[i - 1];
  }
  slope[n - 1] = slope[n - 1] / diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) slope[i] = (slope[i] - upper(i) * slope[i + 1]) / diag[i];
  return slope;
}

}  // namespace

SampleInterpolant::SampleInterpolant(std::vector<double> t_s, std::vector<Eigen::Vector3d> values,
                                     Interpolation kind)
    : t_(std::move(t_s)), y_(std::move(values)), kind_(kind) {
  if (t_.empty()) throw std::invalid_argument("interpolation: no samples");
  if (t_.size() != y_.size()) throw std::invalid_argument("interpolation: times and values differ in count");
  for (std::size_t i = 0; i < t_.size(); ++i) {
    if (!std::isfinite(t_[i]) || !y_[i].allFinite()) {
      throw std::invalid_argument("interpolation: sample " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(t_[i] > t_[i - 1])) {
      throw std::invalid_argument("interpolation: sample times must increase (sample " + std::to_string(i) + ")");
    }
  }
  if (kind_ == Interpolation::cubic_spline && t_.size() < 4) kind_ = Interpolation::linear;
  if (kind_ == Interpolation::cubic_spline) slope_ = not_a_knot_slopes(t_, y_);
}

std::size_t SampleInterpolant::interval_of(double t_s) const {
  // The interval i with t_[i] <= t < t_[i+1]; callers have clamped t to [t_first, t_last].
  std::size_t i = std::min(last_interval_, t_.size() - 2);
  if (t_[i] <= t_s && t_s < t_[i + 1]) return i;
  if (i + 2 < t_.size() && t_[i + 1] <= t_s && t_s < t_[i + 2]) return last_interval_ = i + 1;
  const auto it = std::upper_bound(t_.begin(), t_.end(), t_s);
  i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - t_.begin()) - 1));
  return last_interval_ = std::min(i, t_.size() - 2);
}

Eigen::Vector3d SampleInterpolant::at(double t_s) const {
  if (t_.size() == 1 || t_s <= t_.front()) return y_.front();
  if (t_s >= t_.back()) return y_.back();
  const std::size_t i = interval_of(t_s);
  static const Eigen::Vector3d no_slope = Eigen::Vector3d::Zero();
  const bool spline = kind_ == Interpolation::cubic_spline;
  return interpolate_in_interval(kind_, t_[i], t_[i + 1], y_[i], y_[i + 1], spline ? slope_[i] : no_slope,
                                 spline ? slope_[i + 1] : no_slope, t_s);
}

}  // namespace hil::reconstruction
