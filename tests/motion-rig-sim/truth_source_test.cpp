// The rig node's truth sources: the servo's achieved motion at the paper's maximal bench laws (tracking
// error within the rig figure of II.C), the mounting pose, and the calibration and locomotion kinds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hil/rig/calibration_motions.hpp"
#include "hil/rig/rig_node.hpp"
#include "hil/rig/truth_source.hpp"

namespace {

using namespace hil::rig;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

hil::v1::RigConfig bench(hil::v1::MotionKind kind, double amplitude, hil::v1::Axis axis, std::int64_t duration_ns) {
  hil::v1::RigConfig c;
  auto* law = c.mutable_law();
  law->set_kind(kind);
  law->set_axis(axis);
  law->set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  if (kind == hil::v1::MOTION_KIND_ROTATION) law->set_amplitude_rad(amplitude);
  else law->set_amplitude_m(amplitude);
  law->set_frequency_hz(1.0);
  c.set_sample_period_ns(100'000);
  c.set_pose_sample_period_ns(100'000);
  c.set_gravity_m_s2(9.80665);
  c.set_duration_ns(duration_ns);
  *c.mutable_servo() = default_rig_servo();
  c.mutable_servo()->set_enabled(true);
  return c;
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = b.conjugate() * a;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

struct Tracking {
  double angle_max_deg = 0, position_max_m = 0;
};
// Achieved (the node's truth frames) against commanded, every 0.1 ms over the run.
Tracking track_through_the_node(const hil::v1::RigConfig& c) {
  RigNode node;
  hil::v1::Configure configure;
  *configure.mutable_rig() = c;
  node.configure(configure);
  const auto commanded = make_commanded_source(c);
  Tracking r;
  for (std::int64_t t_end = 250'000'000; t_end <= c.duration_ns(); t_end += 250'000'000) {
    hil::v1::Frame step;
    step.mutable_rig_step()->set_t_end_ns(t_end);
    const auto frame = node.step(step);
    const auto& b = frame.rig_state();
    for (std::uint32_t j = 0; j < b.pose_sample_count(); ++j) {
      const std::int64_t t = b.pose_t_first_ns() + j * b.pose_sample_period_ns();
      const int p = static_cast<int>(j);
      const Eigen::Vector3d pos(b.position_m(3 * p), b.position_m(3 * p + 1), b.position_m(3 * p + 2));
      const Eigen::Quaterniond q(b.orientation_wxyz(4 * p), b.orientation_wxyz(4 * p + 1), b.orientation_wxyz(4 * p + 2),
                                 b.orientation_wxyz(4 * p + 3));
      const Kinematics k = commanded->at(t);
      r.angle_max_deg = std::max(r.angle_max_deg, angle_between(q, k.orientation) * kDeg);
      r.position_max_m = std::max(r.position_max_m, (pos - k.position_m).norm());
    }
  }
  return r;
}

TEST(ServoTruth, MaximalBenchRotationTracksWithinThePapersRigFigure) {
  clear_servo_trajectory_memory();
  const auto r = track_through_the_node(bench(hil::v1::MOTION_KIND_ROTATION, 60.0 / kDeg, hil::v1::AXIS_Z, 1'500'000'000));
  std::printf("bench rotation 60 deg 1 Hz on the servo: max tracking error %.4g deg, %.3g m\n", r.angle_max_deg,
              r.position_max_m);
  RecordProperty("angle_max_deg", std::to_string(r.angle_max_deg));
  EXPECT_LT(r.angle_max_deg, 2e-2);   // paper II.C
  EXPECT_GT(r.angle_max_deg, 1e-4);   // the truth is the servo's, not the law
  EXPECT_EQ(r.position_max_m, 0.0);   // the origin stays on the table's axis
}

TEST(ServoTruth, MaximalBenchTranslationTracksWithinThePapersRigFigure) {
  clear_servo_trajectory_memory();
  const auto r = track_through_the_node(bench(hil::v1::MOTION_KIND_TRANSLATION, 0.5, hil::v1::AXIS_X, 1'500'000'000));
  std::printf("bench translation 0.5 m 1 Hz on the servo: max tracking error %.3g m, %.3g deg\n", r.position_max_m,
              r.angle_max_deg);
  RecordProperty("position_max_m", std::to_string(r.position_max_m));
  EXPECT_LT(r.position_max_m, 1e-3);  // paper II.C
  EXPECT_GT(r.position_max_m, 1e-6);
  EXPECT_EQ(r.angle_max_deg, 0.0);
}

TEST(ServoTruth, TheTableTurnsAboutTheDeviceAxisWhereverTheUnitIsMounted) {
  // Mounted pitched by 90 deg and rotated about device x: the table's axis is R0·x in the world, and the
  // gyroscopes see the rate on x only.
  clear_servo_trajectory_memory();
  auto c = bench(hil::v1::MOTION_KIND_ROTATION, 60.0 / kDeg, hil::v1::AXIS_X, 600'000'000);
  c.mutable_law()->set_initial_pitch_rad(kPi / 2);
  c.mutable_law()->set_initial_yaw_rad(0.3);
  const auto truth = make_truth_source(c);
  truth->prepare(c.duration_ns());
  const auto commanded = make_commanded_source(c);
  const Eigen::Quaterniond q0(rotation_from_ypr(0.0, kPi / 2, 0.3));
  for (std::int64_t t = 0; t <= c.duration_ns(); t += 10'000'000) {
    const Kinematics k = truth->at(t);
    EXPECT_NEAR(k.angular_velocity_rad_s.y(), 0.0, 1e-15);
    EXPECT_NEAR(k.angular_velocity_rad_s.z(), 0.0, 1e-15);
    // The achieved orientation is R0 · Rot(x, θ): the table axis in the world stays R0·x.
    const Eigen::Vector3d axis_world = k.orientation * Eigen::Vector3d::UnitX();
    EXPECT_NEAR((axis_world - q0 * Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
    EXPECT_LT(angle_between(k.orientation, commanded->at(t).orientation) * kDeg, 2e-2);
  }
}

TEST(ServoTruth, WithoutTheServoTheTruthIsTheCommandedLawBitForBit) {
  auto c = bench(hil::v1::MOTION_KIND_ROTATION, 60.0 / kDeg, hil::v1::AXIS_Z, 0);
  c.mutable_servo()->set_enabled(false);
  const auto truth = make_truth_source(c);
  const MotionLawModel law(c.law(), c.gravity_m_s2());
  for (std::int64_t t = 0; t <= 1'000'000'000; t += 1'300'000) {
    const Kinematics a = truth->at(t), b = law.at(static_cast<double>(t) * 1e-9);
    EXPECT_EQ(a.orientation.coeffs(), b.orientation.coeffs());
    EXPECT_EQ(a.specific_force_m_s2, b.specific_force_m_s2);
  }
}

TEST(ServoTruth, ACombinedLawRunsBothAxesWithinThePapersRigFigure) {
  // The table (60 deg about z) rides on the carriage (0.5 m along x), mounted yawed by 30 deg.
  clear_servo_trajectory_memory();
  auto c = bench(hil::v1::MOTION_KIND_COMBINED, 60.0 / kDeg, hil::v1::AXIS_Z, 1'000'000'000);
  c.mutable_law()->set_amplitude_rad(60.0 / kDeg);
  c.mutable_law()->set_amplitude_m(0.0);
  c.mutable_law()->set_translation_axis(hil::v1::AXIS_X);
  c.mutable_law()->set_translation_amplitude_m(0.5);
  c.mutable_law()->set_initial_yaw_rad(kPi / 6);
  const auto r = track_through_the_node(c);
  EXPECT_LT(r.angle_max_deg, 2e-2);
  EXPECT_LT(r.position_max_m, 1e-3);
  EXPECT_GT(r.angle_max_deg, 1e-4);
  EXPECT_GT(r.position_max_m, 1e-6);
  // The commanded combination is the rotation law's orientation and the translation law's position.
  const auto combined = make_commanded_source(c);
  auto rotation = c, translation = c;
  rotation.mutable_law()->set_kind(hil::v1::MOTION_KIND_ROTATION);
  translation.mutable_law()->set_kind(hil::v1::MOTION_KIND_TRANSLATION);
  translation.mutable_law()->set_axis(hil::v1::AXIS_X);
  translation.mutable_law()->set_amplitude_m(0.5);
  const MotionLawModel rot(rotation.law(), 9.80665), trans(translation.law(), 9.80665);
  for (std::int64_t t = 0; t <= 1'000'000'000; t += 7'000'000) {
    const Kinematics k = combined->at(t), kr = rot.at(t * 1e-9), kt = trans.at(t * 1e-9);
    EXPECT_LT(angle_between(k.orientation, kr.orientation), 1e-12);
    EXPECT_LT((k.position_m - kt.position_m).norm(), 1e-12);
    EXPECT_LT((k.angular_velocity_rad_s - kr.angular_velocity_rad_s).norm(), 1e-12);
    // Specific force in the turning frame: R^T (a - g) with the carriage's a.
    EXPECT_LT((k.specific_force_m_s2 - k.orientation.conjugate() * (kt.acceleration_m_s2 + Eigen::Vector3d(0, 0, 9.80665))).norm(), 1e-9);
  }
  clear_servo_trajectory_memory();
}

TEST(ServoTruth, TheServoNeedsTheRunsDuration) {
  auto c = bench(hil::v1::MOTION_KIND_ROTATION, 1.0, hil::v1::AXIS_Z, 0);
  try {
    make_truth_source(c);
    FAIL() << "accepted a servo without a duration";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rig.duration_ns"), std::string::npos);
  }
}

TEST(ProgramTruth, CalibrationFacesAndLocomotionStartAndEndStill) {
  hil::v1::RigConfig c;
  c.set_gravity_m_s2(9.80665);
  auto* law = c.mutable_law();
  law->set_kind(hil::v1::MOTION_KIND_CALIBRATION_FACES);
  law->set_calibration_dwell_s(6.0);
  law->set_calibration_turn_s(2.0);
  const auto faces = make_commanded_source(c);
  const auto schedule = CalibrationSchedule::static_faces();
  const auto end_ns = static_cast<std::int64_t>(schedule.duration_s() * 1e9);
  EXPECT_EQ(faces->at(0).specific_force_m_s2.z(), 9.80665);
  EXPECT_EQ(faces->at(end_ns).angular_velocity_rad_s.norm(), 0.0);
  // The second face (z down) reads -1 g on z in the middle of its dwell.
  EXPECT_NEAR(faces->at(11'000'000'000).specific_force_m_s2.z(), -9.80665, 1e-9);

  law->set_kind(hil::v1::MOTION_KIND_LOCOMOTION);
  law->set_locomotion_task(hil::v1::LOCOMOTION_TASK_SIT_TO_STAND);
  law->set_locomotion_duration_s(1.2);
  law->set_locomotion_peak_pitch_rad(0.6);
  law->set_locomotion_peak_pitch_fraction(0.4);
  law->set_locomotion_anteroposterior_m(0.2);
  law->set_locomotion_vertical_m(0.4);
  law->set_locomotion_vertical_onset_fraction(0.35);
  law->set_start_time_s(1.0);
  const auto task = make_commanded_source(c);
  const Kinematics before = task->at(500'000'000), after = task->at(3'000'000'000);
  EXPECT_EQ(before.velocity_m_s.norm(), 0.0);
  EXPECT_EQ(after.velocity_m_s.norm(), 0.0);
  EXPECT_NEAR(after.position_m.x(), 0.2, 1e-12);
  EXPECT_NEAR(after.position_m.z(), 0.4, 1e-12);
  law->set_locomotion_duration_s(30.0);  // outside the task's range
  EXPECT_THROW(make_commanded_source(c), std::invalid_argument);
}

}  // namespace
