// Scenario and profile files: what they accept, and how they say what is wrong.
#include <gtest/gtest.h>

#include <fstream>

#include <unistd.h>

#include "hil/run/scenario.hpp"

namespace {

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";

TEST(Config, DefaultScenarioLoads) {
  const auto s = hil::harness::load_scenario(std::filesystem::path(HIL_SOURCE_DIR) / "scenarios/rotation_60deg_1hz.yaml", kProfiles);
  EXPECT_EQ(s.name, "rotation_60deg_1hz");
  EXPECT_EQ(s.duration_s, 4.0);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.rig.law().kind(), hil::v1::MOTION_KIND_ROTATION);
  EXPECT_NEAR(s.rig.law().amplitude_rad(), 60 * 3.14159265358979 / 180, 1e-12);
  EXPECT_EQ(s.profile.channels_size(), 7);
  EXPECT_EQ(s.rig.sample_period_ns(), s.profile.analog_step_ns());
}

TEST(Config, EveryShippedScenarioLoads) {
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(HIL_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(hil::harness::load_scenario(entry.path(), kProfiles)) << entry.path();
  }
}

TEST(Config, PaperProfileConvertsUnitsToSi) {
  const auto p = hil::harness::load_profile(kProfiles / "paper.yaml");
  EXPECT_EQ(p.amplifier_gain(), 10);
  EXPECT_EQ(p.filter_cutoff_hz(), 14);
  const auto& gyro = p.channels(3);
  EXPECT_EQ(gyro.name(), "gyro_x");
  EXPECT_NEAR(gyro.sensitivity_v_per_unit(), 0.67e-3 * 180 / 3.14159265358979, 1e-9);  // V per rad/s
  EXPECT_NEAR(gyro.noise_rms_unit(), 0.1 * 3.14159265358979 / 180, 1e-12);
  const auto& acc = p.channels(0);
  EXPECT_NEAR(acc.sensitivity_v_per_unit(), 0.1 / 9.80665, 1e-12);  // 100 mV/g
  EXPECT_NEAR(acc.range_max_unit(), 2 * 9.80665, 1e-12);
}

TEST(Config, EveryShippedProfileLoadsAndIdealHasNoErrors) {
  for (const char* name : {"ideal", "paper", "worn"}) {
    const auto p = hil::harness::load_profile(kProfiles / (std::string(name) + ".yaml"));
    EXPECT_EQ(p.name(), name);
    EXPECT_EQ(p.channels_size(), 7);
  }
  const auto ideal = hil::harness::load_profile(kProfiles / "ideal.yaml");
  for (const auto& c : ideal.channels()) {
    EXPECT_EQ(c.noise_rms_unit(), 0) << c.name();
    EXPECT_EQ(c.offset_range_unit(), 0) << c.name();
    EXPECT_EQ(c.sensitivity_error_range(), 0) << c.name();
    EXPECT_EQ(c.misalignment_range_rad(), 0) << c.name();
  }
  // The paper's II.E ranges, in SI.
  const auto paper = hil::harness::load_profile(kProfiles / "paper.yaml");
  EXPECT_DOUBLE_EQ(paper.channels(0).offset_range_unit(), 0.5e-2);
  EXPECT_DOUBLE_EQ(paper.channels(0).sensitivity_error_range(), 2e-4);
  EXPECT_DOUBLE_EQ(paper.channels(3).sensitivity_error_range(), 1e-3);
  EXPECT_NEAR(paper.channels(3).misalignment_range_rad(), 0.06 * 3.14159265358979 / 180, 1e-12);
}

TEST(Config, ProfileErrorNamesFileLineAndField) {
  const auto file = std::filesystem::temp_directory_path() / "hil-config-test-profile.yaml";
  std::string text = hil::harness::load_profile(kProfiles / "paper.yaml").name();  // just to check it loads
  std::ifstream in(kProfiles / "paper.yaml");
  std::stringstream all;
  all << in.rdbuf();
  text = all.str();
  text.replace(text.find("gain: 10"), 8, "gain: -1");
  std::ofstream(file) << text;
  try {
    hil::harness::load_profile(file);
    FAIL() << "accepted a negative gain";
  } catch (const hil::harness::ConfigError& e) {
    EXPECT_EQ(e.field(), "amplifier.gain");
    EXPECT_NE(std::string(e.what()).find(file.string() + ":"), std::string::npos) << e.what();
    EXPECT_GT(e.line(), 1);
  }
}

TEST(Config, ReconstructionCalibrationMustBeAReadableCalibrationFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("hil-config-test-calibration-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string head = "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\n";
  std::ofstream(dir / "s.yaml") << head << "reconstruction:\n  calibration: missing.json\n";
  try {
    hil::harness::load_scenario(dir / "s.yaml", kProfiles);
    FAIL() << "accepted a missing calibration file";
  } catch (const hil::harness::ConfigError& e) {
    EXPECT_EQ(e.field(), "reconstruction.calibration");
    EXPECT_EQ(e.line(), 9);
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "t.yaml") << head << "reconstruction:\n  interpolation: quadratic\n";
  EXPECT_THROW(hil::harness::load_scenario(dir / "t.yaml", kProfiles), hil::harness::ConfigError);
  std::ofstream(dir / "u.yaml") << head << "reconstruction:\n  interpolation: linear\n";
  EXPECT_EQ(hil::harness::load_scenario(dir / "u.yaml", kProfiles).interpolation, "linear");
  std::filesystem::remove_all(dir);
}

}  // namespace
