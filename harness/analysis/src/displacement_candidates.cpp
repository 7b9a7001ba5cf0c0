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

nlohmann::json displacement_candidates(const hil::reconstruction::ImuRecord& record,
                                       const hil::reconstruction::InitialState& initial,
                                       const hil::reconstruction::ReconstructionOptions& options,
                                       const hil::reconstruction::Trajectory& trajectory,
                                       const std::function<TruePoseAt(double t_s)>& truth_at) {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> error_m;
  for (const auto& estimate : trajectory.samples) {
    t_s.push_back(estimate.t_s);
    error_m.push_back(estimate.position_m - truth_at(estimate.t_s).position_m);
  }
  // true_tilt: a′ re-expressed so that the estimated orientation carries it to the world as the true one
  // would, R_est·a″ = R_true·a′; the orientation's own integration (eq. 1, from ω) is unchanged. Between
  // samples a″ is interpolated as a′ is, the same interpolation error.
  hil::reconstruction::ImuRecord true_tilt = record;
  size_t k = 0;
  for (size_t i = 0; i < record.t_s.size(); ++i) {
    while (k + 1 < trajectory.samples.size() && trajectory.samples[k].t_s < record.t_s[i]) ++k;
    const Eigen::Matrix3d& r_est = trajectory.samples[k].orientation;
    true_tilt.specific_force_m_s2[i] =
        r_est.transpose() * truth_at(record.t_s[i]).orientation * record.specific_force_m_s2[i];
  }
  const auto tilt_free = hil::reconstruction::reconstruct(true_tilt, initial, options);
  std::vector<double> true_tilt_error_m;
  for (const auto& estimate : tilt_free.samples) {
    true_tilt_error_m.push_back((estimate.position_m - truth_at(estimate.t_s).position_m).norm());
  }
  return {{"true_tilt", error_statistics(true_tilt_error_m)},
          {"detrended_linear", error_statistics(detrended_error_m(t_s, error_m, 1))},
          {"detrended_quadratic", error_statistics(detrended_error_m(t_s, error_m, 2))}};
}

}  // namespace hil::harness
