// Scenario fields of the rig's fidelity: the servo, calibration and locomotion kinds, VICON, and the
// board layout file with its lever arms.
#include <gtest/gtest.h>

#include <fstream>
#include <numbers>

#include "hil/device/sensor_model.hpp"
#include "hil/run/scenario.hpp"
#include "hil/rig/truth_source.hpp"

namespace {

const std::filesystem::path kScenarios = std::filesystem::path(HIL_SOURCE_DIR) / "scenarios";
const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto file = std::filesystem::temp_directory_path() / ("hil-rig-config-" + name);
  std::ofstream(file) << text;
  return file;
}

TEST(RigConfig, BenchScenariosRunTheServoAndTheOthersDoNot) {
  for (const char* name : {"bench_rotation_60deg_1hz", "bench_translation_0p5m_1hz"}) {
    const auto s = hil::harness::load_scenario(kScenarios / (std::string(name) + ".yaml"), kProfiles);
    EXPECT_TRUE(s.rig.servo().enabled()) << name;
    EXPECT_TRUE(s.vicon.has_value()) << name;
    EXPECT_EQ(s.board_layout_file.filename(), "board_4x5cm.yaml");
  }
  // The paper's Tables I and II are simulations: the commanded law is their truth.
  for (const char* name : {"rotation_60deg_1hz", "translation_0p5m_1hz", "static_level", "oven_ramp_static"}) {
    const auto s = hil::harness::load_scenario(kScenarios / (std::string(name) + ".yaml"), kProfiles);
    EXPECT_FALSE(s.rig.servo().enabled()) << name;
  }
}

// Paper II.E: the temperature varies at 0.02 °C/s; its sign is drawn per trial (direction: per_trial),
// so the seed decides it, the same seed the same way, and both signs occur over seeds.
TEST(RigConfig, APerTrialRampGoesUpOrDownByTheSeed) {
  int up = 0, down = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const auto s = hil::harness::load_scenario(kScenarios / "rotation_60deg_1hz_paper_model.yaml", kProfiles, seed);
    ASSERT_EQ(s.rig.oven().stages_size(), 1);
    const auto& stage = s.rig.oven().stages(0);
    EXPECT_EQ(stage.rate_c_per_s(), 0.02);
    const double target = stage.target_c();
    ASSERT_TRUE(target == 35.0 || target == 15.0) << target;
    (target > 25 ? up : down) += 1;
    EXPECT_EQ(hil::harness::load_scenario(kScenarios / "rotation_60deg_1hz_paper_model.yaml", kProfiles, seed).rig.oven().stages(0).target_c(),
              target);
  }
  EXPECT_GT(up, 10);
  EXPECT_GT(down, 10);
}

TEST(RigConfig, TheBoardLayoutSetsEachSensorsPositionAndAxis) {
  const auto s = hil::harness::load_scenario(kScenarios / "bench_rotation_60deg_1hz.yaml", kProfiles);
  for (const auto& c : s.profile.channels()) {
    if (c.name() == "acc_y") {
      ASSERT_EQ(c.position_m_size(), 3);
      EXPECT_DOUBLE_EQ(c.position_m(0), 0.0);
      EXPECT_DOUBLE_EQ(c.position_m(1), 0.015);
      EXPECT_DOUBLE_EQ(c.position_m(2), -0.005);
      EXPECT_EQ(c.axis(), hil::v1::AXIS_Y);
    }
  }
}

// Paper II.C: the specific force at each accelerometer carries its own lever arm. A constant-rate spin
// about the vertical device z axis (the calibration's plateau) gives the centripetal −ω²·r⊥ there.
TEST(RigConfig, AConstantRateSpinGivesTheCentripetalTermAtEachAccelerometer) {
  const auto s = hil::harness::load_scenario(kScenarios / "calibration_constant_rates.yaml", kProfiles);
  const auto truth = hil::rig::make_commanded_source(s.rig);
  // First mounting (z up), first run: +10 deg/s, plateau from 1 s to 7 s.
  const hil::rig::Kinematics k = truth->at(4'000'000'000);
  const double omega = 10.0 * std::numbers::pi / 180.0;
  ASSERT_NEAR(k.angular_velocity_rad_s.z(), omega, 1e-12);
  ASSERT_EQ(k.angular_acceleration_rad_s2.norm(), 0.0);
  int accelerometers = 0;
  for (auto c : s.profile.channels()) {
    if (c.kind() != hil::v1::CHANNEL_KIND_ACCELEROMETER) continue;
    c.set_position_error_range_m(0);  // the nominal layout
    const hil::device::SensorModel model(c, 1);
    const Eigen::Vector3d r(c.position_m(0), c.position_m(1), c.position_m(2));
    const Eigen::Vector3d f =
        model.at_position(k.specific_force_m_s2, k.angular_velocity_rad_s, k.angular_acceleration_rad_s2);
    const Eigen::Vector3d r_perpendicular(r.x(), r.y(), 0.0);
    const Eigen::Vector3d expected = k.specific_force_m_s2 - omega * omega * r_perpendicular;
    EXPECT_NEAR((f - expected).norm(), 0.0, 1e-12) << c.name();
    EXPECT_GT(omega * omega * r_perpendicular.norm(), 1e-4) << c.name() << " has a lever arm";
    ++accelerometers;
  }
  EXPECT_EQ(accelerometers, 3);
}

TEST(RigConfig, BoardLayoutErrorsNameTheLayoutFileLineAndField) {
  struct Case {
    const char* name;
    std::string layout;
    std::string field;
    int line;
  };
  const std::string head = "name: b\nsize_mm: [40, 50, 20]\nsensors:\n";
  const Case cases[] = {
      {"unknown_sensor", head + "  - {name: acc_w, axis: x, position_mm: [0, 0, 0]}\n", "sensors[0].name", 4},
      {"off_board", head + "  - {name: acc_x, axis: x, position_mm: [0, 0, 0]}\n  - {name: acc_y, axis: y, position_mm: [30, 0, 0]}\n",
       "sensors[1].position_mm", 5},
      {"bad_axis", head + "  - {name: acc_x, axis: q, position_mm: [0, 0, 0]}\n", "sensors[0].axis", 4},
      {"typo", head + "  - {name: acc_x, axis: x, positon_mm: [0, 0, 0]}\n", "sensors[0].position_mm", 4},
  };
  for (const auto& c : cases) {
    const auto layout = write(std::string(c.name) + "-layout.yaml", c.layout);
    const auto scenario = write(std::string(c.name) + ".yaml",
                                "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: " +
                                    (kProfiles / "paper.yaml").string() + "\n  board_layout: " + layout.string() + "\n");
    try {
      hil::harness::load_scenario(scenario, kProfiles);
      FAIL() << c.name << ": accepted";
    } catch (const hil::harness::ConfigError& e) {
      EXPECT_EQ(e.field(), c.field) << c.name << ": " << e.what();
      EXPECT_EQ(e.line(), c.line) << c.name << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(layout.string() + ":", 0), 0u) << e.what();
    }
  }
}

TEST(RigConfig, ALocomotionSubjectIsDrawnFromTheSeed) {
  const auto file = kScenarios / "locomotion_sit_to_stand.yaml";
  const auto a = hil::harness::load_scenario(file, kProfiles);
  const auto b = hil::harness::load_scenario(file, kProfiles);
  const auto c = hil::harness::load_scenario(file, kProfiles, 7);
  EXPECT_EQ(a.rig.law().locomotion_duration_s(), b.rig.law().locomotion_duration_s());
  EXPECT_NE(a.rig.law().locomotion_duration_s(), c.rig.law().locomotion_duration_s());
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.vicon->seed, 7u);
  EXPECT_GE(a.rig.law().locomotion_duration_s(), 0.9);
  EXPECT_LE(a.rig.law().locomotion_duration_s(), 2.0);
}

}  // namespace

namespace {

// motion.kind recorded: the file is read by the loader and recorded as an input (so campaigns fingerprint
// it), its samples travel in the law; a bad file names the recording's line and column at motion.file.
TEST(RigConfig, ARecordedMotionIsReadAsAnInputAndBadFilesAreNamed) {
  const auto file = std::filesystem::path(HIL_SOURCE_DIR) / "tests/harness/run/recorded/recorded_rotation.yaml";
  const auto s = hil::harness::load_scenario(file, kProfiles);
  EXPECT_EQ(s.rig.law().kind(), hil::v1::MOTION_KIND_RECORDED);
  EXPECT_EQ(s.rig.law().recorded_t_s_size(), 251);
  EXPECT_EQ(s.rig.law().recorded_smoothing_hz(), 10.0);
  bool listed = false;
  for (const auto& f : s.input_files) listed |= f.field == "motion.file" && f.path.filename() == "rotation_60deg_1hz.csv";
  EXPECT_TRUE(listed);

  const auto csv = write("bad-recording.csv", "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0.01,0,0,zero,1,0,0,0\n");
  const auto scenario = write("bad-recording.yaml", "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: recorded\n  file: " +
                                                        csv.filename().string() + "\ndevice:\n  profile: paper\n");
  try {
    hil::harness::load_scenario(scenario, kProfiles);
    FAIL() << "accepted";
  } catch (const hil::harness::ConfigError& e) {
    EXPECT_EQ(e.field(), "motion.file") << e.what();
    EXPECT_NE(std::string(e.what()).find(csv.string() + ":3:4: z_m: 'zero' is not a finite number"), std::string::npos) << e.what();
  }
  // A recording that is not at rest at its start is refused at motion.
  const auto moving = write("moving-recording.csv", "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0.01,0.01,0,0,1,0,0,0\n"
                                                    "0.02,0.02,0,0,1,0,0,0\n0.03,0.03,0,0,1,0,0,0\n0.04,0.04,0,0,1,0,0,0\n");
  const auto moving_scenario = write("moving-recording.yaml", "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: recorded\n  file: " +
                                                                  moving.filename().string() + "\ndevice:\n  profile: paper\n");
  try {
    hil::harness::load_scenario(moving_scenario, kProfiles);
    FAIL() << "accepted";
  } catch (const hil::harness::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("does not start at rest"), std::string::npos) << e.what();
  }
}

}  // namespace
