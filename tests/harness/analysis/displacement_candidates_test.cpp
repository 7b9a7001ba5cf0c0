// The candidate definitions of the paper's displacement figure on constructed cases whose answer is known.
#include "hil/analysis/displacement_candidates.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace hil::harness {
namespace {

constexpr double kG = 9.80665;

TEST(DetrendedError, RemovesItsPolynomialExactlyAndKeepsWhatIsLeft) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> line, parabola;
  for (int i = 0; i <= 400; ++i) {
    const double s = i / 100.0;
    t.push_back(s);
    line.emplace_back(0.01 + 0.02 * s, -0.03 * s, 0.005);
    parabola.emplace_back(0.01 + 0.02 * s + 0.004 * s * s, 0.001 * s * s, -0.002 * s);
  }
  for (double e : detrended_error_m(t, line, 1)) EXPECT_LT(e, 1e-12);
  for (double e : detrended_error_m(t, parabola, 2)) EXPECT_LT(e, 1e-12);
  // A line does not remove a parabola: the residual of 0.004·s² (+0.001·s²) over [0, 4] s is its
  // departure from its best line, (0.016 + 0.004)·... at the ends: about (a·T²/8) per axis.
  double max_left = 0;
  for (double e : detrended_error_m(t, parabola, 1)) max_left = std::max(max_left, e);
  const double expected = std::hypot(0.004, 0.001) * 16.0 / 6.0;  // max |s² − best line| on [0, T] is T²/6
  EXPECT_NEAR(max_left, expected, 0.02 * expected);
  EXPECT_THROW(detrended_error_m(t, line, 3), std::invalid_argument);
}

// A still, level unit whose x gyro reads a bias: the estimate tilts, gravity leaks into its position
// (g·b·t³/6), while the unit never moved. With gravity removed through the true orientation the leak is gone.
TEST(DisplacementCandidates, TrueTiltRemovesTheGravityLeakOfAGyroBias) {
  const double bias_rad_s = 0.01;
  hil::reconstruction::ImuRecord record;
  for (int i = 0; i <= 800; ++i) {
    record.t_s.push_back(i / 200.0);
    record.angular_velocity_rad_s.emplace_back(bias_rad_s, 0, 0);
    record.specific_force_m_s2.emplace_back(0, 0, kG);
  }
  hil::reconstruction::InitialState initial;
  hil::reconstruction::ReconstructionOptions options;
  options.gravity_m_s2 = kG;
  const auto trajectory = hil::reconstruction::reconstruct(record, initial, options);
  DisplacementCandidates candidates(record, initial, options);
  for (const auto& estimate : trajectory.samples) {
    candidates.add(estimate.t_s, estimate.orientation, estimate.position_m, Eigen::Matrix3d::Identity(),
                   Eigen::Vector3d::Zero());
  }
  const nlohmann::json c = candidates.finish();

  const double as_defined_final_m = trajectory.samples.back().position_m.norm();
  const double t = record.t_s.back();
  EXPECT_NEAR(as_defined_final_m, kG * bias_rad_s * t * t * t / 6, 0.01 * as_defined_final_m);
  EXPECT_LT(c["true_tilt"]["max_m"].get<double>(), 1e-6);
  // A cubic is not a parabola: the quadratic detrend leaves part of it, less than the line does.
  const double quadratic = c["detrended_quadratic"]["max_m"].get<double>();
  const double linear = c["detrended_linear"]["max_m"].get<double>();
  EXPECT_GT(quadratic, 0);
  EXPECT_LT(quadratic, linear);
  EXPECT_LT(linear, as_defined_final_m);
  for (const char* name : {"true_tilt", "detrended_linear", "detrended_quadratic"}) {
    for (const char* key : {"final_m", "max_m", "mean_m", "rms_m"}) EXPECT_TRUE(c[name].contains(key)) << name << key;
  }
}

}  // namespace
}  // namespace hil::harness
