// The rig's kinematics against closed forms and against their own derivatives.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hil/rig/motion_law.hpp"

namespace {

using hil::rig::Kinematics;
using hil::rig::MotionLawModel;
constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;

hil::v1::MotionLaw rotation(hil::v1::Axis axis, double amplitude_deg, double frequency_hz, uint32_t periods = 0) {
  hil::v1::MotionLaw law;
  law.set_kind(hil::v1::MOTION_KIND_ROTATION);
  law.set_axis(axis);
  law.set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  law.set_amplitude_rad(amplitude_deg * kPi / 180);
  law.set_frequency_hz(frequency_hz);
  law.set_periods(periods);
  return law;
}

hil::v1::MotionLaw translation(hil::v1::Axis axis, double amplitude_m, double frequency_hz) {
  hil::v1::MotionLaw law;
  law.set_kind(hil::v1::MOTION_KIND_TRANSLATION);
  law.set_axis(axis);
  law.set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  law.set_amplitude_m(amplitude_m);
  law.set_frequency_hz(frequency_hz);
  return law;
}

double angle_about_z(const Kinematics& k) {
  const Eigen::Matrix3d r = k.orientation.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

TEST(MotionLaw, StaticLevelFeelsGravityUpOnZ) {
  hil::v1::MotionLaw law;
  law.set_kind(hil::v1::MOTION_KIND_STATIC);
  const Kinematics k = MotionLawModel(law, kG).at(1.234);
  EXPECT_NEAR(k.specific_force_m_s2.x(), 0, 1e-15);
  EXPECT_NEAR(k.specific_force_m_s2.y(), 0, 1e-15);
  EXPECT_NEAR(k.specific_force_m_s2.z(), kG, 1e-15);
  EXPECT_EQ(k.angular_velocity_rad_s.norm(), 0.0);
}

TEST(MotionLaw, StaticTiltedByPitchSeesGravityOnX) {
  hil::v1::MotionLaw law;
  law.set_kind(hil::v1::MOTION_KIND_STATIC);
  law.set_initial_pitch_rad(-kPi / 2);
  const Kinematics k = MotionLawModel(law, kG).at(0.0);
  // z up, right hand about y: a pitch of -90 deg turns the device x axis up, so the accelerometer on
  // x reads +g (docs/motion-rig.md: conventions).
  EXPECT_NEAR(k.specific_force_m_s2.x(), kG, 1e-12);
  EXPECT_NEAR(k.specific_force_m_s2.z(), 0, 1e-12);
}

TEST(MotionLaw, RotationMatchesClosedForm) {
  const double a = 60 * kPi / 180, f = 1.0;
  const MotionLawModel model(rotation(hil::v1::AXIS_Z, 60, f), kG);
  for (double t : {0.0, 0.1, 0.25, 0.5, 0.77, 1.0, 2.3}) {
    const Kinematics k = model.at(t);
    const double w = 2 * kPi * f;
    EXPECT_NEAR(angle_about_z(k), a / 2 * (1 - std::cos(w * t)), 1e-12) << t;
    EXPECT_NEAR(k.angular_velocity_rad_s.z(), a / 2 * w * std::sin(w * t), 1e-12) << t;
    EXPECT_NEAR(k.angular_acceleration_rad_s2.z(), a / 2 * w * w * std::cos(w * t), 1e-12) << t;
    EXPECT_NEAR(k.specific_force_m_s2.z(), kG, 1e-12);  // rotation about the vertical: gravity stays on z
  }
}

TEST(MotionLaw, PeakRateIsPiAF) {
  // The rest-to-rest law peaks at π·A·f at mid-period (PAPER_NOTES: 188 deg/s for 60 deg at 1 Hz).
  const MotionLawModel model(rotation(hil::v1::AXIS_X, 60, 1.0), kG);
  EXPECT_NEAR(model.at(0.25).angular_velocity_rad_s.x() * 180 / kPi, kPi * 60 * 1.0, 1e-9);
}

TEST(MotionLaw, StartsAndEndsStillAtTheStartPose) {
  const MotionLawModel model(rotation(hil::v1::AXIS_Y, 45, 0.5, 2), kG);
  for (double t : {0.0, 2.0, 4.0, 5.0}) {
    const Kinematics k = model.at(t);
    EXPECT_NEAR(k.angular_velocity_rad_s.norm(), 0, 1e-12) << t;
    EXPECT_NEAR(k.orientation.angularDistance(Eigen::Quaterniond::Identity()), 0, 1e-12) << t;
  }
  // After its two periods the law holds still.
  EXPECT_EQ(model.at(4.5).angular_acceleration_rad_s2.norm(), 0.0);
}

TEST(MotionLaw, RatesAreTheDerivativeOfTheOrientation) {
  const MotionLawModel model(rotation(hil::v1::AXIS_X, 60, 1.0), kG);
  const double h = 1e-6;
  for (double t : {0.1, 0.4, 0.9}) {
    const Eigen::Quaterniond q0 = model.at(t - h).orientation, q1 = model.at(t + h).orientation;
    // Body rate from the quaternion derivative: ω = 2 q* dq/dt.
    const Eigen::Quaterniond dq = q0.conjugate() * q1;
    const Eigen::AngleAxisd aa(dq);
    const Eigen::Vector3d omega = aa.axis() * aa.angle() / (2 * h);
    EXPECT_NEAR((omega - model.at(t).angular_velocity_rad_s).norm(), 0, 1e-6) << t;
  }
}

TEST(MotionLaw, RotationAboutHorizontalAxisTiltsGravity) {
  const MotionLawModel model(rotation(hil::v1::AXIS_X, 60, 1.0), kG);
  const Kinematics k = model.at(0.5);  // roll = 60 deg
  EXPECT_NEAR(k.specific_force_m_s2.y(), kG * std::sin(60 * kPi / 180), 1e-12);
  EXPECT_NEAR(k.specific_force_m_s2.z(), kG * std::cos(60 * kPi / 180), 1e-12);
}

TEST(MotionLaw, TranslationMatchesClosedForm) {
  const double a = 0.5, f = 1.0, w = 2 * kPi * f;
  const MotionLawModel model(translation(hil::v1::AXIS_X, a, f), kG);
  for (double t : {0.0, 0.1, 0.25, 0.5, 0.8}) {
    const Kinematics k = model.at(t);
    EXPECT_NEAR(k.position_m.x(), a / 2 * (1 - std::cos(w * t)), 1e-12);
    EXPECT_NEAR(k.velocity_m_s.x(), a / 2 * w * std::sin(w * t), 1e-12);
    EXPECT_NEAR(k.acceleration_m_s2.x(), a / 2 * w * w * std::cos(w * t), 1e-12);
    EXPECT_NEAR(k.specific_force_m_s2.x(), a / 2 * w * w * std::cos(w * t), 1e-12);
    EXPECT_NEAR(k.specific_force_m_s2.z(), kG, 1e-12);
  }
  // Peak acceleration of the paper's translation law: (A/2)(2πf)² ≈ 1 g (PAPER_NOTES).
  EXPECT_NEAR(model.at(0).acceleration_m_s2.x(), 0.25 * w * w, 1e-12);
}

TEST(MotionLaw, StartTimeDelaysTheLaw) {
  auto law = rotation(hil::v1::AXIS_Z, 30, 1.0);
  law.set_start_time_s(1.0);
  const MotionLawModel model(law, kG);
  EXPECT_EQ(model.at(0.5).angular_velocity_rad_s.norm(), 0.0);
  EXPECT_NEAR(model.at(1.25).angular_velocity_rad_s.z(), 15 * kPi / 180 * 2 * kPi, 1e-12);
}

TEST(MotionLaw, EveryShapeStartsAndEndsStillAtTheStartPose) {
  for (auto shape : {hil::v1::MOTION_SHAPE_ONE_MINUS_COS, hil::v1::MOTION_SHAPE_SINE, hil::v1::MOTION_SHAPE_CYCLOIDAL,
                     hil::v1::MOTION_SHAPE_MINIMUM_JERK}) {
    auto law = rotation(hil::v1::AXIS_Y, 30, 0.5, 1);
    law.set_shape(shape);
    const MotionLawModel model(law, kG);
    for (double t : {0.0, 2.0, 3.0}) {
      const Kinematics k = model.at(t);
      EXPECT_NEAR(k.angular_velocity_rad_s.norm(), 0, 1e-12) << shape << " t=" << t;
      EXPECT_NEAR(k.orientation.angularDistance(Eigen::Quaterniond::Identity()), 0, 1e-12) << shape << " t=" << t;
    }
    EXPECT_GT(model.at(0.5).angular_velocity_rad_s.norm(), 0.1) << shape;  // and moves in between
  }
}

TEST(MotionLaw, BadParametersNameTheField) {
  auto law = rotation(hil::v1::AXIS_Z, 60, 1.0);
  law.set_frequency_hz(0);
  try {
    MotionLawModel model(law, kG);
    FAIL() << "accepted frequency 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frequency_hz"), std::string::npos) << e.what();
  }
  law = rotation(hil::v1::AXIS_UNSPECIFIED, 60, 1.0);
  EXPECT_THROW(MotionLawModel(law, kG), std::invalid_argument);
  law = rotation(hil::v1::AXIS_Z, -1, 1.0);
  EXPECT_THROW(MotionLawModel(law, kG), std::invalid_argument);
}

}  // namespace
