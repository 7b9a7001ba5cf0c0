// Calibration motions: still with the right gravity on each face; constant rates about the vertical
// turntable axis; smooth and continuous everywhere.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hil/rig/calibration_motions.hpp"
#include "invalid_argument_message.hpp"

namespace {

using namespace hil::rig;
constexpr double kG = 9.80665;
constexpr double kDegToRad = std::numbers::pi / 180.0;

TEST(StaticFaces, StillDuringEachDwellWithGravityOnTheUpAxis) {
  const CalibrationSchedule schedule = CalibrationSchedule::static_faces();
  EXPECT_DOUBLE_EQ(schedule.duration_s(), 6 * 6.0 + 5 * 2.0);
  int dwells = 0;
  for (const CalibrationSegment& s : schedule.segments()) {
    if (s.kind != CalibrationSegment::Kind::dwell) continue;
    ++dwells;
    EXPECT_DOUBLE_EQ(s.duration_s, 6.0);
    for (int k = 0; k <= 12; ++k) {
      const Kinematics kin = schedule.at(s.start_s + s.duration_s * k / 12.0 * (1 - 1e-12));
      EXPECT_EQ(kin.angular_velocity_rad_s.norm(), 0.0) << s.label;
      EXPECT_EQ(kin.angular_acceleration_rad_s2.norm(), 0.0) << s.label;
      // The accelerometer on the up axis reads +1 g, the other two read zero.
      EXPECT_LT((kin.specific_force_m_s2 - kG * face_up_axis_device(s.face)).norm(), 1e-12) << s.label;
    }
  }
  EXPECT_EQ(dwells, 6);
}

TEST(StaticFaces, EveryFaceIsVisitedOnce) {
  const CalibrationSchedule schedule = CalibrationSchedule::static_faces();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const CalibrationSegment& s : schedule.segments()) {
    if (s.kind == CalibrationSegment::Kind::dwell) sum += face_up_axis_device(s.face) + face_up_axis_device(s.face).cwiseAbs();
  }
  // Each axis once up and once down: |+| + |-| contributions sum to 2 per axis.
  EXPECT_LT((sum - Eigen::Vector3d(2, 2, 2)).norm(), 1e-12);
}

void expect_continuous_and_consistent(const CalibrationSchedule& schedule) {
  // At every boundary: orientation continuous, rate zero or continuous; ω matches the orientation's
  // derivative (device frame) by central differences.
  for (const CalibrationSegment& s : schedule.segments()) {
    const double t = s.start_s;
    if (t == 0.0) continue;
    const Kinematics a = schedule.at(t - 1e-9), b = schedule.at(t + 1e-9);
    EXPECT_LT(a.orientation.angularDistance(b.orientation), 1e-8) << s.label;
    EXPECT_LT((a.angular_velocity_rad_s - b.angular_velocity_rad_s).norm(), 1e-6) << s.label;
  }
  const double h = 1e-5;
  for (double t = 0.37; t < schedule.duration_s(); t += 0.731) {
    const Kinematics k = schedule.at(t);
    const Eigen::Quaterniond dq = schedule.at(t - h).orientation.conjugate() * schedule.at(t + h).orientation;
    const Eigen::AngleAxisd aa(dq);
    const Eigen::Vector3d omega_fd = aa.axis() * aa.angle() / (2 * h);
    EXPECT_LT((omega_fd - k.angular_velocity_rad_s).norm(), 1e-6) << "t = " << t;
    const Eigen::Vector3d alpha_fd =
        (schedule.at(t + h).angular_velocity_rad_s - schedule.at(t - h).angular_velocity_rad_s) / (2 * h);
    EXPECT_LT((alpha_fd - k.angular_acceleration_rad_s2).norm(), 1e-5) << "t = " << t;
  }
}

TEST(StaticFaces, TurnsAreSmoothAndConsistent) {
  expect_continuous_and_consistent(CalibrationSchedule::static_faces());
}

TEST(ConstantRates, EveryRateBothDirectionsInSixMountings) {
  const CalibrationSchedule schedule = CalibrationSchedule::constant_rates();
  int runs = 0;
  for (const CalibrationSegment& s : schedule.segments()) {
    if (s.kind != CalibrationSegment::Kind::constant_rate) continue;
    ++runs;
    const Eigen::Vector3d up = face_up_axis_device(s.face);
    EXPECT_LT((s.axis_device - up).norm(), 1e-15);  // about the vertical turntable axis
    const double rate_deg_s = std::abs(s.rate_rad_s) / kDegToRad;
    EXPECT_GE(rate_deg_s, 10.0 - 1e-9);
    EXPECT_LE(rate_deg_s, 60.0 + 1e-9);
    // On the plateau: constant rate about the axis, zero angular acceleration, gravity fixed on it.
    for (int k = 0; k <= 10; ++k) {
      const double t = s.start_s + s.ramp_s + (s.duration_s - 2 * s.ramp_s) * k / 10.0;
      const Kinematics kin = schedule.at(t);
      EXPECT_LT((kin.angular_velocity_rad_s - s.rate_rad_s * up).norm(), 1e-12) << s.label;
      EXPECT_LT(kin.angular_acceleration_rad_s2.norm(), 1e-12) << s.label;
      EXPECT_LT((kin.specific_force_m_s2 - kG * up).norm(), 1e-9) << s.label;
    }
    // Ramps start and end still.
    EXPECT_LT(schedule.at(s.start_s + 1e-12).angular_velocity_rad_s.norm(), 1e-9);
    EXPECT_LT(schedule.at(s.end_s() - 1e-12).angular_velocity_rad_s.norm(), 1e-9);
  }
  EXPECT_EQ(runs, 6 * 6 * 2);
}

TEST(ConstantRates, PositiveAndNegativeRunsPairUp) {
  const CalibrationSchedule schedule = CalibrationSchedule::constant_rates();
  double sum = 0;
  for (const CalibrationSegment& s : schedule.segments()) {
    if (s.kind == CalibrationSegment::Kind::constant_rate) sum += s.rate_rad_s;
  }
  EXPECT_NEAR(sum, 0.0, 1e-12);
}

TEST(ConstantRates, RampsAreSmoothAndConsistent) {
  ConstantRateOptions o;
  o.rates_deg_s = {10, 60};
  o.mountings = {Face::z_up, Face::x_down};
  expect_continuous_and_consistent(CalibrationSchedule::constant_rates(o));
}

TEST(CalibrationOptions, BadParametersAreRejectedNamingTheField) {
  const auto message = hil::rig::test::invalid_argument_message;
  StaticFacesOptions faces;
  faces.dwell_s = -6;
  EXPECT_NE(message([&] { CalibrationSchedule::static_faces(faces); }).find("calibration.dwell_s"), std::string::npos);
  ConstantRateOptions rates;
  rates.rates_deg_s = {10, -20};
  EXPECT_NE(message([&] { CalibrationSchedule::constant_rates(rates); }).find("calibration.rates_deg_s[1]"),
            std::string::npos);
  rates = {};
  rates.ramp_s = 0;
  EXPECT_NE(message([&] { CalibrationSchedule::constant_rates(rates); }).find("calibration.ramp_s"), std::string::npos);
}

}  // namespace
