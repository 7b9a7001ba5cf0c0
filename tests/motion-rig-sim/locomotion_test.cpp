// Locomotion tasks: still at both ends, within the stated ranges, exact derivatives, seeded variability.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hil/rig/locomotion.hpp"
#include "invalid_argument_message.hpp"

namespace {

using namespace hil::rig;
constexpr double kDeg = std::numbers::pi / 180.0;
const LocomotionTask kTasks[] = {LocomotionTask::sit_to_stand, LocomotionTask::stand_to_sit,
                                 LocomotionTask::gait_initiation};

class LocomotionTest : public ::testing::TestWithParam<LocomotionTask> {};

void expect_still(const ShapeSample& s, const char* what, double t) {
  EXPECT_NEAR(s.d1, 0.0, 1e-12) << what << " at t = " << t;
  EXPECT_NEAR(s.d2, 0.0, 1e-12) << what << " at t = " << t;
}

TEST_P(LocomotionTest, StartsAndEndsStill) {
  const LocomotionParams p = nominal_locomotion(GetParam());
  LocomotionPlacement placement;
  placement.start_time_s = 0.5;
  const LocomotionTrajectory traj(p, placement);
  for (const double t : {0.0, 0.5, traj.end_time_s(), traj.end_time_s() + 1.0}) {
    const SagittalSample s = traj.sagittal(t);
    expect_still(s.pitch_rad, "pitch", t);
    expect_still(s.anteroposterior_m, "ap", t);
    expect_still(s.vertical_m, "vertical", t);
  }
  const SagittalSample start = traj.sagittal(0.5), end = traj.sagittal(traj.end_time_s());
  EXPECT_EQ(start.pitch_rad.value, 0.0);
  EXPECT_EQ(start.anteroposterior_m.value, 0.0);
  EXPECT_EQ(start.vertical_m.value, 0.0);
  // Upright at the end; displaced as the task says.
  EXPECT_NEAR(end.pitch_rad.value, 0.0, 1e-12);
  switch (p.task) {
    case LocomotionTask::sit_to_stand:
      EXPECT_NEAR(end.anteroposterior_m.value, p.anteroposterior_m, 1e-12);
      EXPECT_NEAR(end.vertical_m.value, p.vertical_m, 1e-12);
      break;
    case LocomotionTask::stand_to_sit:
      EXPECT_NEAR(end.anteroposterior_m.value, -p.anteroposterior_m, 1e-12);
      EXPECT_NEAR(end.vertical_m.value, -p.vertical_m, 1e-12);
      break;
    case LocomotionTask::gait_initiation:
      EXPECT_NEAR(end.anteroposterior_m.value, p.anteroposterior_m, 1e-12);
      EXPECT_NEAR(end.vertical_m.value, 0.0, 1e-12);
      break;
  }
  const Kinematics k_end = traj.at(traj.end_time_s() + 1.0);
  EXPECT_NEAR(k_end.specific_force_m_s2.z(), 9.80665, 1e-9);
}

TEST_P(LocomotionTest, PeaksAsParametrised) {
  const LocomotionParams p = nominal_locomotion(GetParam());
  const LocomotionTrajectory traj(p);
  double peak_pitch = 0, t_peak = 0, min_vertical = 0;
  for (int k = 0; k <= 10000; ++k) {
    const double t = p.duration_s * k / 10000.0;
    const SagittalSample s = traj.sagittal(t);
    if (s.pitch_rad.value > peak_pitch) {
      peak_pitch = s.pitch_rad.value;
      t_peak = t;
    }
    min_vertical = std::min(min_vertical, s.vertical_m.value);
  }
  EXPECT_NEAR(peak_pitch, p.peak_pitch_rad, 1e-9);
  EXPECT_NEAR(t_peak / p.duration_s, p.peak_pitch_fraction, 2e-4);
  if (p.task == LocomotionTask::gait_initiation) EXPECT_NEAR(min_vertical, -p.vertical_m, 1e-9);
}

TEST_P(LocomotionTest, DerivativesMatchFiniteDifferences) {
  const LocomotionParams p = nominal_locomotion(GetParam());
  const LocomotionTrajectory traj(p);
  const double h = 1e-6;
  for (double t = 0.013; t < p.duration_s; t += 0.0371) {
    const SagittalSample s = traj.sagittal(t), lo = traj.sagittal(t - h), hi = traj.sagittal(t + h);
    EXPECT_NEAR(s.pitch_rad.d1, (hi.pitch_rad.value - lo.pitch_rad.value) / (2 * h), 1e-6);
    EXPECT_NEAR(s.pitch_rad.d2, (hi.pitch_rad.d1 - lo.pitch_rad.d1) / (2 * h), 1e-5);
    EXPECT_NEAR(s.anteroposterior_m.d1, (hi.anteroposterior_m.value - lo.anteroposterior_m.value) / (2 * h), 1e-6);
    EXPECT_NEAR(s.vertical_m.d2, (hi.vertical_m.d1 - lo.vertical_m.d1) / (2 * h), 1e-5);
    // Kinematics: ω is the pitch rate about world y, seen in the device frame.
    const Kinematics k = traj.at(t);
    EXPECT_NEAR((k.orientation * k.angular_velocity_rad_s - Eigen::Vector3d(0, s.pitch_rad.d1, 0)).norm(), 0.0, 1e-12);
  }
}

TEST_P(LocomotionTest, SubjectsVaryWithinTheStatedRanges) {
  const LocomotionTask task = GetParam();
  const LocomotionRanges r = locomotion_ranges(task);
  double sum_duration = 0;
  const int n = 400;
  for (int subject = 0; subject < n; ++subject) {
    const LocomotionParams p = draw_subject(task, 42, subject);
    EXPECT_NO_THROW(validate(p));
    EXPECT_GE(p.duration_s, r.duration_s.min);
    EXPECT_LE(p.duration_s, r.duration_s.max);
    EXPECT_GE(p.peak_pitch_rad, r.peak_pitch_rad.min);
    EXPECT_LE(p.peak_pitch_rad, r.peak_pitch_rad.max);
    sum_duration += p.duration_s;
  }
  EXPECT_NEAR(sum_duration / n, r.duration_s.nominal, 3 * r.duration_s.sd / std::sqrt(n) + 1e-3);
}

TEST_P(LocomotionTest, SameSeedSameTrajectoryDifferentSeedDifferent) {
  const LocomotionTask task = GetParam();
  const LocomotionParams a = draw_subject(task, 7, 3), b = draw_subject(task, 7, 3);
  const LocomotionParams c = draw_subject(task, 8, 3), d = draw_subject(task, 7, 4);
  const LocomotionTrajectory ta(a), tb(b), tc(c), td(d);
  double same = 0, other_seed = 0, other_subject = 0;
  for (double t = 0; t < 2.0; t += 0.01) {
    same += std::abs(ta.sagittal(t).pitch_rad.value - tb.sagittal(t).pitch_rad.value);
    other_seed += std::abs(ta.sagittal(t).pitch_rad.value - tc.sagittal(t).pitch_rad.value);
    other_subject += std::abs(ta.sagittal(t).vertical_m.value - td.sagittal(t).vertical_m.value);
  }
  EXPECT_EQ(same, 0.0);
  EXPECT_GT(other_seed, 1e-3);
  EXPECT_GT(other_subject, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(AllTasks, LocomotionTest, ::testing::ValuesIn(kTasks),
                         [](const auto& info) { return std::string(locomotion_task_name(info.param)); });

TEST(Locomotion, SitToStandLastsAbout1point2s) {
  EXPECT_DOUBLE_EQ(nominal_locomotion(LocomotionTask::sit_to_stand).duration_s, 1.2);  // paper II.D
}

TEST(Locomotion, FlexionTiltsTheTrunkForward) {
  const LocomotionParams p = nominal_locomotion(LocomotionTask::sit_to_stand);
  const LocomotionTrajectory traj(p);
  const Kinematics k = traj.at(p.peak_pitch_fraction * p.duration_s);
  const Eigen::Vector3d trunk_up = k.orientation * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(trunk_up.x(), std::sin(p.peak_pitch_rad), 1e-9);  // towards +x, forward
}

TEST(Locomotion, BadParametersAreRejectedNamingTheField) {
  const auto message = hil::rig::test::invalid_argument_message;
  LocomotionParams p = nominal_locomotion(LocomotionTask::sit_to_stand);
  p.duration_s = 3.0;
  EXPECT_NE(message([&] { validate(p); }).find("locomotion.sit_to_stand.duration_s"), std::string::npos);
  p = nominal_locomotion(LocomotionTask::gait_initiation);
  p.anteroposterior_m = -0.5;
  EXPECT_NE(message([&] { LocomotionTrajectory t(p); }).find("locomotion.gait_initiation.anteroposterior_m"),
            std::string::npos);
  p = nominal_locomotion(LocomotionTask::stand_to_sit);
  p.peak_pitch_rad = 80 * kDeg;
  EXPECT_NE(message([&] { validate(p); }).find("locomotion.stand_to_sit.peak_pitch_rad"), std::string::npos);
  EXPECT_NE(message([] { locomotion_task_from_name("jump"); }).find("locomotion.task"), std::string::npos);
}

}  // namespace
