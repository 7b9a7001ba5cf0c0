#include "hil/analysis/displacement_candidates.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hil::harness {
namespace {

nlohmann::json error_statistics(const std::vector<double>& error_m) {
  double max = 0, sum = 0, sum_sq = 0;
  for (double e : error_m) {
    max = std::max(max, e);
    sum += e;
    sum_sq += e * e;
  }
  const double n = static_cast<double>(error_m.size());
  return {{"final_m", error_m.empty() ? 0.0 : error_m.back()},
          {"max_m", max},
          {"mean_m", n > 0 ? sum / n : 0.0},
          {"rms_m", n > 0 ? std::sqrt(sum_sq / n) : 0.0}};
}

}  // namespace

std::vector<double> detrended_error_m(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& error_m,
                                      int degree) {
  if (degree < 1 || degree > 2) throw std::invalid_argument("detrended_error_m: degree must be 1 or 2");
  if (t_s.size() != error_m.size()) throw std::invalid_argument("detrended_error_m: one error per instant");
  const Eigen::Index n = static_cast<Eigen::Index>(t_s.size());
  if (n <= degree) return std::vector<double>(t_s.size(), 0.0);
  // Time from the first instant, scaled to [0, 1], keeps the normal equations well conditioned.
  const double t0 = t_s.front(), span = std::max(t_s.back() - t_s.front(), 1e-12);
  Eigen::MatrixXd basis(n, degree + 1);
  Eigen::MatrixXd values(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = (t_s[static_cast<size_t>(i)] - t0) / span;
    for (int k = 0; k <= degree; ++k) basis(i, k) = std::pow(u, k);
    values.row(i) = error_m[static_cast<size_t>(i)].transpose();
  }
  const Eigen::MatrixXd coefficients = basis.colPivHouseholderQr().solve(values);
  const Eigen::MatrixXd residual = values - basis * coefficients;
  std::vector<double> out(t_s.size());
  for (Eigen::Index i = 0; i < n; ++i) out[static_cast<size_t>(i)] = residual.row(i).norm();
  return out;
}

DisplacementCandidates::DisplacementCandidates(hil::reconstruction::ImuRecord record,
                                               const hil::reconstruction::InitialState& initial,
                                               const hil::reconstruction::ReconstructionOptions& options)
    : record_(std::move(record)), initial_(initial), options_(options) {}

void DisplacementCandidates::add(double t_s, const Eigen::Matrix3d& estimated_orientation,
                                 const Eigen::Vector3d& estimated_position_m, const Eigen::Matrix3d& true_orientation,
                                 const Eigen::Vector3d& true_position_m) {
  t_s_.push_back(t_s);
  error_m_.push_back(estimated_position_m - true_position_m);
  true_position_m_.push_back(true_position_m);
  estimated_orientation_.push_back(estimated_orientation);
  true_orientation_.push_back(true_orientation);
}

nlohmann::json DisplacementCandidates::finish() const {
  // true_tilt: a′ re-expressed so that the estimated orientation carries it to the world as the true one
  // would, R_est·a″ = R_true·a′; the orientation's own integration (eq. 1, from ω) is unchanged. Between
  // samples a″ is interpolated as a′ is, the same interpolation error. The compared instants are the
  // record's (from the first on), so the orientations are taken at the nearest instant not before.
  hil::reconstruction::ImuRecord true_tilt = record_;
  size_t k = 0;
  for (size_t i = 0; i < record_.t_s.size() && !t_s_.empty(); ++i) {
    while (k + 1 < t_s_.size() && t_s_[k] < record_.t_s[i]) ++k;
    true_tilt.specific_force_m_s2[i] =
        estimated_orientation_[k].transpose() * true_orientation_[k] * record_.specific_force_m_s2[i];
  }
  std::vector<double> true_tilt_error_m;
  if (!t_s_.empty()) {
    const auto tilt_free = hil::reconstruction::reconstruct(true_tilt, initial_, options_);
    size_t j = 0;
    for (const auto& estimate : tilt_free.samples) {
      while (j + 1 < t_s_.size() && t_s_[j] < estimate.t_s) ++j;
      true_tilt_error_m.push_back((estimate.position_m - true_position_m_[j]).norm());
    }
  }
  return {{"true_tilt", error_statistics(true_tilt_error_m)},
          {"detrended_linear", error_statistics(detrended_error_m(t_s_, error_m_, 1))},
          {"detrended_quadratic", error_statistics(detrended_error_m(t_s_, error_m_, 2))}};
}

}  // namespace hil::harness
