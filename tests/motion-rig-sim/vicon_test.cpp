// The virtual VICON: exact rigid fit without noise, pose error within the paper's budget with noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hil/rig/vicon.hpp"
#include "invalid_argument_message.hpp"

namespace {

using namespace hil::rig;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

RigidPose known_pose() {
  RigidPose p;
  p.position_m = {0.31, -1.2, 0.95};
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
  return p;
}

TEST(Vicon, NoiseFreeMarkersGiveThePoseExactly) {
  ViconOptions o;
  o.marker_noise_sd_m = 0.0;
  ViconReference vicon(o);
  const RigidPose truth = known_pose();
  const ViconFrame f = vicon.sample(0, truth);
  EXPECT_LT((f.pose.position_m - truth.position_m).norm(), 1e-12);
  EXPECT_LT(f.pose.orientation.angularDistance(truth.orientation), 1e-12);
  EXPECT_LT(f.fit_rms_m, 1e-12);
}

TEST(Vicon, PoseErrorWithinThePapersBudget) {
  ViconReference vicon;  // defaults: 5e-6 m per coordinate, 0.15 m cluster
  const RigidPose truth = known_pose();
  const int n = 20000;
  double max_p = 0, max_a = 0, ss_p = 0, ss_a = 0;
  for (int k = 0; k < n; ++k) {
    const ViconFrame f = vicon.sample(k, truth);
    const double ep = (f.pose.position_m - truth.position_m).norm();
    const double ea = f.pose.orientation.angularDistance(truth.orientation);
    max_p = std::max(max_p, ep);
    max_a = std::max(max_a, ea);
    ss_p += ep * ep;
    ss_a += ea * ea;
  }
  std::printf("vicon pose error over %d frames: position rms %.3g m max %.3g m; orientation rms %.3g deg max %.3g deg\n",
              n, std::sqrt(ss_p / n), max_p, std::sqrt(ss_a / n) * kRadToDeg, max_a * kRadToDeg);
  EXPECT_LT(max_p, 5e-4);
  EXPECT_LT(max_a * kRadToDeg, 1e-2);
}

TEST(Vicon, SamplesAt1000HzWithTheTriggerOffset) {
  ViconOptions o;
  o.trigger_offset_ns = 250'000;  // VICON clock 0.25 ms ahead of the rig's
  ViconReference vicon(o);
  const auto frames = vicon.record(
      [](std::int64_t t_ns) {
        RigidPose p;
        p.position_m = {1e-9 * static_cast<double>(t_ns), 0, 0};  // 1 m/s along x
        return p;
      },
      0, 1'000'000'000);
  // Rig times 0.75 ms, 1.75 ms, ... up to 999.75 ms: 1000 frames.
  ASSERT_EQ(frames.size(), 1000u);
  EXPECT_EQ(frames.front().t_ns, 1'000'000);
  EXPECT_EQ(vicon.rig_time_ns(1), 750'000);
  for (std::size_t k = 1; k < frames.size(); ++k) EXPECT_EQ(frames[k].t_ns - frames[k - 1].t_ns, 1'000'000);
  // The reconstructed x is the truth at the rig time, within the noise.
  EXPECT_NEAR(frames.front().pose.position_m.x(), 0.75e-3, 1e-4);
}

TEST(Vicon, SameSeedSameNoise) {
  ViconReference a, b;
  ViconOptions o;
  o.seed = 2;
  ViconReference c(o);
  const RigidPose truth = known_pose();
  const ViconFrame fa = a.sample(5, truth), fb = b.sample(5, truth), fc = c.sample(5, truth);
  EXPECT_EQ(fa.markers_world_m[0], fb.markers_world_m[0]);
  EXPECT_NE(fa.markers_world_m[0], fc.markers_world_m[0]);
}

TEST(Vicon, BadParametersAreRejectedNamingTheField) {
  const auto message = hil::rig::test::invalid_argument_message;
  ViconOptions o;
  o.markers_device_m = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.2, 0, 0)};
  EXPECT_NE(message([&] { ViconReference v(o); }).find("vicon.markers_device_m"), std::string::npos);
  o = {};
  o.marker_noise_sd_m = -1;
  EXPECT_NE(message([&] { ViconReference v(o); }).find("vicon.marker_noise_sd_m"), std::string::npos);
  o = {};
  o.sample_rate_hz = 0;
  EXPECT_NE(message([&] { ViconReference v(o); }).find("vicon.sample_rate_hz"), std::string::npos);
}

}  // namespace
