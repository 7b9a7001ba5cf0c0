// The rig's fidelity through `hil run`: the servo's truth and its tracking report, the VICON reference,
// trajectory reuse across runs (same bits), and bad rig parameters (exit 2, file:line:field).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "../run_helpers.hpp"

namespace {

using hil::test::hil;
using hil::test::read_file;
using hil::test::scratch;
using hil::test::summary;

TEST(RigRun, BenchRotationReportsTrackingAndVicon) {
  const auto dir = scratch("bench-rotation");
  const auto r = hil("scenarios/bench_rotation_60deg_1hz.yaml --transport inproc --duration 1.5 --quiet --out " +
                         dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  const auto& t = s["rig"]["tracking_error"];
  // Paper II.C: < 2e-2 deg at maximal bench conditions; the truth is the servo's, not the law.
  EXPECT_LT(t["angle_max_deg"].get<double>(), 2e-2);
  EXPECT_GT(t["angle_rms_deg"].get<double>(), 0.0);
  EXPECT_LE(t["angle_rms_deg"].get<double>(), t["angle_max_deg"].get<double>());
  EXPECT_TRUE(s["rig"]["within_paper_figure"].get<bool>());
  EXPECT_EQ(t["samples"].get<int>(), 1501);
  // VICON: one frame per ms, reconstructed within the paper's budget (II.D: 5e-4 m, 1e-2 deg).
  const auto& v = s["vicon"];
  EXPECT_EQ(v["frames"].get<int>(), 1501);
  EXPECT_LT(v["reconstruction_error"]["angle_max_deg"].get<double>(), 1e-2);
  EXPECT_LT(v["reconstruction_error"]["position_max_m"].get<double>(), 5e-4);
  const std::string csv = read_file(dir / "vicon.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1502);  // header + frames
}

TEST(RigRun, AReusedServoTrajectoryGivesTheSameBits) {
  const auto cache = scratch("rig-cache");
  const auto a = scratch("reuse-a"), b = scratch("reuse-b"), c = scratch("reuse-c");
  const std::string args = "scenarios/bench_translation_0p5m_1hz.yaml --duration 1 --quiet --rig-cache " + cache.string();
  ASSERT_EQ(hil(args + " --transport ipc --out " + a.string(), a).exit_code, 0);
  ASSERT_TRUE(std::filesystem::exists(cache));
  ASSERT_EQ(std::distance(std::filesystem::directory_iterator(cache), std::filesystem::directory_iterator()), 1);
  const auto file = *std::filesystem::directory_iterator(cache);
  const auto written = std::filesystem::last_write_time(file);
  ASSERT_EQ(hil(args + " --transport inproc --out " + b.string(), b).exit_code, 0);  // from the file
  EXPECT_EQ(std::filesystem::last_write_time(file), written) << "the cache file was reused, not rewritten";
  ASSERT_EQ(hil("scenarios/bench_translation_0p5m_1hz.yaml --duration 1 --quiet --transport ipc --out " + c.string(), c)
                .exit_code, 0);  // no cache at all
  for (const auto& d : {b, c}) {
    EXPECT_EQ(read_file(a / "truth.csv"), read_file(d / "truth.csv")) << d;
    EXPECT_EQ(read_file(a / "vicon.csv"), read_file(d / "vicon.csv")) << d;
    EXPECT_EQ(summary(a)["radio"]["radio_bin_sha256"], summary(d)["radio"]["radio_bin_sha256"]) << d;
  }
  EXPECT_LT(summary(a)["rig"]["tracking_error"]["position_max_m"].get<double>(), 1e-3);  // paper II.C
}

TEST(RigRun, TheViconTriggerOffsetShiftsItsFramesAgainstTheRigClock) {
  // VICON 2 ms behind the rig: frame k is taken at rig time k + 2 ms.
  const auto dir = scratch("vicon-offset");
  std::filesystem::create_directories(dir.parent_path());
  const auto file = dir.string() + ".yaml";
  std::ofstream(file) << "name: x\nduration_s: 0.1\nseed: 3\nmotion:\n  kind: rotation\n  axis: z\n  amplitude_deg: 60\n"
                         "  frequency_hz: 1\ndevice:\n  profile: ideal\noutput:\n  vicon: {trigger_offset_ms: -2}\n";
  ASSERT_EQ(hil(file + " --transport inproc --quiet --out " + dir.string(), dir).exit_code, 0);
  std::istringstream csv(read_file(dir / "vicon.csv"));
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header.rfind("frame,t_vicon_s,t_rig_s,", 0), 0u) << header;
  EXPECT_EQ(first.rfind("0,0,0.002,", 0), 0u) << first;
  const auto s = summary(dir);
  EXPECT_EQ(s["vicon"]["frames"].get<int>(), 99);  // rig times 2..100 ms
  EXPECT_EQ(s["vicon"]["trigger"]["offset_ns"].get<int64_t>(), -2'000'000);
  EXPECT_LT(s["vicon"]["reconstruction_error"]["angle_max_deg"].get<double>(), 1e-2);
}

struct BadRig {
  const char* name;
  const char* text;
  const char* expected;
};
class BadRigTest : public ::testing::TestWithParam<BadRig> {};

TEST_P(BadRigTest, IsRejectedWithFileLineAndField) {
  const auto& p = GetParam();
  hil::test::expect_scenario_refused(std::string("rig-") + p.name, p.text, p.expected);
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, BadRigTest,
    ::testing::Values(
        // A full ±60 deg sine at 1 Hz peaks at 290 deg/s at the table: beyond the 12 V supply.
        BadRig{"beyond_reach",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: rotation\n  axis: z\n  shape: sine\n"
               "  amplitude_deg: 60\n  frequency_hz: 1\nrig:\n  servo: on\ndevice:\n  profile: paper\n",
               "5: motion: rig.servo is on and cannot follow this law: motion.rate: "},
        BadRig{"negative_gear_ratio",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: rotation\n  axis: z\n  amplitude_deg: 60\n"
               "  frequency_hz: 1\nrig:\n  servo: on\n  gear_ratio: -20\ndevice:\n  profile: paper\n",
               "11: rig.gear_ratio: must be in"},
        BadRig{"unknown_rig_field",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: static\nrig:\n  servoo: on\ndevice:\n  profile: paper\n",
               "7: rig.servoo: unknown field"},
        BadRig{"servo_on_a_locomotion",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: locomotion\n  task: sit_to_stand\nrig:\n  servo: on\n"
               "device:\n  profile: paper\n",
               "8: rig.servo: only rotation, translation and combined"},
        BadRig{"unknown_task",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: locomotion\n  task: jump\ndevice:\n  profile: paper\n",
               "6: motion.task: must be one of"},
        BadRig{"negative_rate",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: calibration_rates\n  rates_deg_s: [10, -20]\n"
               "device:\n  profile: paper\n",
               "6: motion.rates_deg_s[1]: must be in (0, 300]"},
        BadRig{"calibration_with_attitude",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: calibration_faces\n  initial_pose: {roll_deg: 10}\n"
               "device:\n  profile: paper\n",
               "5: motion: motion.initial_pose: calibration motions set the orientation"},
        BadRig{"vicon_off_grid",
               "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\noutput:\n"
               "  vicon: {trigger_offset_ms: 0.25}\n",
               "9: output.vicon: its 1000 Hz frames"}),
    [](const auto& info) { return std::string(info.param.name); });

// A recorded motion through `hil run`: the decoded gyro follows the recording's rate (peak π·A·f =
// 188.5 deg/s, as the analytic law), and the rig report states the smoother's noise gains.
TEST(RigRun, ARecordedRotationIsFollowedByTheDecodedGyro) {
  const auto dir = scratch("recorded-rotation");
  const auto r = hil("tests/harness/run/recorded/recorded_rotation.yaml --quiet --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["rig"]["motion_kind"], "recorded");
  const auto& rec = s["rig"]["recorded"];
  EXPECT_EQ(rec["samples"].get<int>(), 251);
  EXPECT_GT(rec["noise_gain"]["acceleration_m_s2_per_m"].get<double>(), 0.0);
  EXPECT_GT(rec["noise_gain"]["rate_rad_s_per_rad"].get<double>(), 0.0);
  bool found = false;
  for (const auto& c : s["channels"]) {
    if (c["name"] != "gyro_z") continue;
    found = true;
    EXPECT_NEAR(c["max"].get<double>(), 188.5, 3.0);
    EXPECT_LT(c["rms_error"].get<double>(), 1.0);
    EXPECT_LT(c["max_error"].get<double>(), 3.0);
  }
  EXPECT_TRUE(found);
}

}  // namespace
