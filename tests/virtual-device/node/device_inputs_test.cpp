// A rig's batch whose arrays disagree with its counts is refused by the device, naming the field, before
// anything indexes it (a rig of one's own may send anything); the harness checks the truth batch the same
// way (hil::transport::rig_batch_shape_problem).
#include <gtest/gtest.h>

#include <stdexcept>

#include "hil/device/device_node.hpp"
#include "hil/run/scenario.hpp"
#include "hil/transport/rig_batch.hpp"
#include "device_steps.hpp"

namespace {

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";

hil::v1::Frame still_step(int64_t step_ns, int64_t& next_sample_ns) {
  return hil::test::device_step(0, 10'000'000, step_ns, next_sample_ns, [](int64_t) {
    return hil::test::RigSample{Eigen::Vector3d(0, 0, 9.80665)};
  });
}

std::string refusal(hil::v1::Frame frame) {
  const auto profile = hil::harness::load_profile(kProfiles / "ideal.yaml");
  hil::device::DeviceNode node;
  hil::v1::Configure configure;
  *configure.mutable_device()->mutable_profile() = profile;
  configure.mutable_device()->set_seed(1);
  node.configure(configure);
  try {
    node.step(frame);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DeviceInputs, ABatchShortOfItsCountIsRefusedNamingTheField) {
  const int64_t step_ns = hil::harness::load_profile(kProfiles / "ideal.yaml").analog_step_ns();
  int64_t next = 0;
  const hil::v1::Frame good = still_step(step_ns, next);
  EXPECT_EQ(hil::transport::rig_batch_shape_problem(good.device_step().rig()), "");
  EXPECT_EQ(refusal(good), "");

  hil::v1::Frame short_force = good;
  short_force.mutable_device_step()->mutable_rig()->mutable_specific_force_m_s2()->RemoveLast();
  EXPECT_EQ(refusal(short_force),
            "device node: the rig's inputs are malformed: specific_force_m_s2 holds 302 numbers, 3 per sample of 101 "
            "expected (303)");

  hil::v1::Frame no_temperature = good;
  no_temperature.mutable_device_step()->mutable_rig()->clear_temperature_c();
  EXPECT_NE(refusal(no_temperature).find("temperature_c holds 0 numbers, 1 per sample of 101"), std::string::npos);

  // The angular acceleration may be absent (no lever arms), not half there.
  hil::v1::Frame no_alpha = good;
  no_alpha.mutable_device_step()->mutable_rig()->clear_angular_acceleration_rad_s2();
  EXPECT_EQ(hil::transport::rig_batch_shape_problem(no_alpha.device_step().rig()), "");
  hil::v1::Frame some_alpha = good;
  some_alpha.mutable_device_step()->mutable_rig()->mutable_angular_acceleration_rad_s2()->Truncate(3);
  EXPECT_NE(refusal(some_alpha).find("angular_acceleration_rad_s2 holds 3 numbers"), std::string::npos);
}

TEST(DeviceInputs, PosesMustHoldTheirNumbersAndLieOnTheSampleGrid) {
  hil::v1::RigStateBatch truth;  // a harness-bound batch: every field on the pose grid
  truth.set_t_first_ns(0);
  truth.set_sample_period_ns(1'000'000);
  truth.set_sample_count(2);
  truth.set_pose_t_first_ns(0);
  truth.set_pose_sample_period_ns(1'000'000);
  truth.set_pose_sample_count(2);
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) {
      truth.add_angular_velocity_rad_s(0);
      truth.add_specific_force_m_s2(0);
      truth.add_position_m(0);
    }
    truth.add_temperature_c(25);
    for (double q : {1.0, 0.0, 0.0, 0.0}) truth.add_orientation_wxyz(q);
  }
  EXPECT_EQ(hil::transport::rig_batch_shape_problem(truth), "");
  auto two_d = truth;
  two_d.mutable_position_m()->Truncate(4);  // a rig that sent x, y only
  EXPECT_EQ(hil::transport::rig_batch_shape_problem(two_d), "position_m holds 4 numbers, 3 per pose of 2 expected (6)");
  auto beyond = truth;
  beyond.set_pose_t_first_ns(1'000'000);  // its second pose at 2 ms, past the samples' last instant
  EXPECT_EQ(hil::transport::rig_batch_shape_problem(beyond),
            "pose 1 at 2000000 ns is not a point of the sample grid (2 samples from 0 ns every 1000000 ns)");
}

}  // namespace
