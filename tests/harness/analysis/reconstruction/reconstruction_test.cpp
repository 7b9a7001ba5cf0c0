#include "hil/reconstruction/reconstruction.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "hil/rig/motion_law.hpp"

namespace hil::reconstruction {
namespace {

constexpr double kG = 9.80665;
constexpr double kDeg = std::numbers::pi / 180;

struct Errors {
  double max_angle_deg = 0;
  double final_angle_deg = 0;
  double max_position_m = 0;
  double final_position_m = 0;
};

// Samples the analytic law at rate_hz (ideal sensors: exact ω and specific force at the instants),
// reconstructs from the true initial state, and compares with the truth at every sample.
Errors run(const hil::v1::MotionLaw& law, double duration_s, double rate_hz, const ReconstructionOptions& options = {},
           ReconstructionStats* stats = nullptr) {
  const hil::rig::MotionLawModel model(law, kG);
  ImuRecord record;
  const int n = static_cast<int>(std::lround(duration_s * rate_hz));
  for (int i = 0; i <= n; ++i) {
    const double t = i / rate_hz;
    const auto k = model.at(t);
    record.t_s.push_back(t);
    record.angular_velocity_rad_s.push_back(k.angular_velocity_rad_s);
    record.specific_force_m_s2.push_back(k.specific_force_m_s2);
  }
  const auto k0 = model.at(0);
  InitialState initial;
  initial.orientation = k0.orientation.toRotationMatrix();
  initial.position_m = k0.position_m;
  initial.velocity_m_s = k0.velocity_m_s;
  ReconstructionOptions o = options;
  o.gravity_m_s2 = kG;
  const Trajectory trajectory = reconstruct(record, initial, o);
  EXPECT_EQ(trajectory.samples.size(), record.t_s.size());
  Errors e;
  for (const auto& s : trajectory.samples) {
    const auto k = model.at(s.t_s);
    const double angle = rotation_angle_between_rad(k.orientation.toRotationMatrix(), s.orientation) / kDeg;
    const double position = (k.position_m - s.position_m).norm();
    e.max_angle_deg = std::max(e.max_angle_deg, angle);
    e.max_position_m = std::max(e.max_position_m, position);
    e.final_angle_deg = angle;
    e.final_position_m = position;
  }
  if (stats) *stats = trajectory.stats;
  return e;
}

hil::v1::MotionLaw rotation_60deg_1hz() {
  hil::v1::MotionLaw law;
  law.set_kind(hil::v1::MOTION_KIND_ROTATION);
  law.set_axis(hil::v1::AXIS_Z);
  law.set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  law.set_amplitude_rad(60 * kDeg);
  law.set_frequency_hz(1);
  return law;
}

hil::v1::MotionLaw translation_0p5m_1hz() {
  hil::v1::MotionLaw law;
  law.set_kind(hil::v1::MOTION_KIND_TRANSLATION);
  law.set_axis(hil::v1::AXIS_X);
  law.set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  law.set_amplitude_m(0.5);
  law.set_frequency_hz(1);
  return law;
}

// The bound: ten times better than the paper's numerical check (0.5e-2 deg, 1e-5 m), at the
// device's own 200 Hz sample rate, over the 4-s interval.
TEST(Reconstruction, PaperRotationOnIdealSamples) {
  ReconstructionStats stats;
  const Errors e = run(rotation_60deg_1hz(), 4.0, 200, {}, &stats);
  EXPECT_LT(e.max_angle_deg, 1e-3);
  EXPECT_LT(e.max_position_m, 1e-6);
  // Eq. 1 does not keep R orthogonal; the drift follows the tolerance (about 20·rtol over 4 s).
  EXPECT_LT(stats.max_orthogonality_error, 100 * ReconstructionOptions{}.relative_tolerance);
  std::printf("rotation 60 deg 1 Hz, 200 Hz samples: max %.3g deg, %.3g m; final %.3g deg, %.3g m; %ld steps\n",
              e.max_angle_deg, e.max_position_m, e.final_angle_deg, e.final_position_m, stats.solver_steps);
}

TEST(Reconstruction, PaperTranslationOnIdealSamples) {
  const Errors e = run(translation_0p5m_1hz(), 4.0, 200);
  EXPECT_LT(e.max_angle_deg, 1e-3);
  EXPECT_LT(e.max_position_m, 1e-6);
  std::printf("translation 0.5 m 1 Hz, 200 Hz samples: max %.3g deg, %.3g m; final %.3g deg, %.3g m\n",
              e.max_angle_deg, e.max_position_m, e.final_angle_deg, e.final_position_m);
}

// A tilted start about another axis: gravity is no longer along the rotation axis, so an orientation
// error leaks into position (½·g·δ·t²).
TEST(Reconstruction, TiltedRotationAboutX) {
  hil::v1::MotionLaw law = rotation_60deg_1hz();
  law.set_axis(hil::v1::AXIS_X);
  law.set_initial_pitch_rad(20 * kDeg);
  law.set_initial_roll_rad(-10 * kDeg);
  const Errors e = run(law, 4.0, 200);
  EXPECT_LT(e.max_angle_deg, 1e-3);
  EXPECT_LT(e.max_position_m, 1e-6);
}

// Why the spline: with linear interpolation of the same samples the error is orders of magnitude larger.
TEST(Reconstruction, LinearInterpolationIsTheLimitingError) {
  ReconstructionOptions linear;
  linear.interpolation = Interpolation::linear;
  const Errors spline_e = run(rotation_60deg_1hz(), 4.0, 200);
  const Errors linear_e = run(rotation_60deg_1hz(), 4.0, 200, linear);
  EXPECT_GT(linear_e.max_angle_deg, 30 * spline_e.max_angle_deg);
  std::printf("rotation, linear interpolation: max %.3g deg, %.3g m\n", linear_e.max_angle_deg, linear_e.max_position_m);
}

TEST(Reconstruction, ConstantSpinIsExact) {
  // ω constant: R(t) = R0·exp([ω]ₓ t); a still point at the origin stays there.
  ImuRecord record;
  const Eigen::Vector3d w(0.3, -0.2, 1.1);
  for (int i = 0; i <= 400; ++i) {
    record.t_s.push_back(i * 0.005);
    record.angular_velocity_rad_s.push_back(w);
    record.specific_force_m_s2.push_back(Eigen::Vector3d::Zero());
  }
  InitialState initial;
  ReconstructionOptions options;
  options.gravity_m_s2 = 0;
  const Trajectory t = reconstruct(record, initial, options);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(w.norm() * 2.0, w.normalized()).toRotationMatrix();
  EXPECT_LT(rotation_angle_between_rad(t.samples.back().orientation, expected), 1e-10);
  EXPECT_LT(t.samples.back().position_m.norm(), 1e-15);
}

TEST(Reconstruction, RejectsBadRecords) {
  ImuRecord empty;
  EXPECT_THROW(reconstruct(empty, {}), std::invalid_argument);
  ImuRecord mismatched;
  mismatched.t_s = {0, 1};
  mismatched.angular_velocity_rad_s = {Eigen::Vector3d::Zero()};
  mismatched.specific_force_m_s2 = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  EXPECT_THROW(reconstruct(mismatched, {}), std::invalid_argument);
}

}  // namespace
}  // namespace hil::reconstruction
