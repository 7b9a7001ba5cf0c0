// The reconstruction in every run: the whole loop on the ideal device, against the floor that the
// 12-bit ADC leaves (docs/reconstruction.md, "The error floor of the ideal device").
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "../run_helpers.hpp"

namespace hil::test {
namespace {

// The ideal device's chains put every null exactly on a code transition, and the nominal conversion reads
// a code as the middle of its step: each channel at rest reads +½ LSB (0.0911 deg/s, 0.00599 m/s²).
// Uncalibrated, that bias is the floor: the orientation error grows at most at √3·½ LSB, so by 4 s it is
// at most 0.63 deg; the tilt it causes leaks gravity into the position, g·ε·t³/6 with ε the tilt rate
// of the two horizontal gyros (√2·½ LSB), plus the accelerometers' own ½·b·t², at most 0.32 m by 4 s.
constexpr double kHalfLsbGyroDegS = 0.0911;
constexpr double kHalfLsbAccM_S2 = 0.00599;
constexpr double kDurationS = 4.0;
const double kAngleFloorDeg = std::sqrt(3.0) * kHalfLsbGyroDegS * kDurationS;
const double kDisplacementFloorM =
    9.80665 * (std::sqrt(2.0) * kHalfLsbGyroDegS * std::numbers::pi / 180) * std::pow(kDurationS, 3) / 6 +
    0.5 * std::sqrt(3.0) * kHalfLsbAccM_S2 * kDurationS * kDurationS;

void expect_within_floor(const std::string& scenario) {
  const auto dir = scratch(scenario);
  const auto r = hil("scenarios/" + scenario + ".yaml --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  ASSERT_TRUE(s.contains("pose")) << s.dump(2);
  const auto& pose = s["pose"];
  ASSERT_FALSE(pose.contains("error")) << pose.dump(2);
  const double angle = pose["angle_error"]["max_deg"].get<double>();
  const double displacement = pose["displacement_error"]["max_m"].get<double>();
  EXPECT_LT(angle, kAngleFloorDeg) << scenario;
  EXPECT_LT(displacement, kDisplacementFloorM) << scenario;
  // The floor is met, not beaten by orders of magnitude: the bias really is there (the test can fail).
  EXPECT_GT(angle, 0.25 * kAngleFloorDeg) << scenario;
  EXPECT_LT(pose["solver"]["max_orthogonality_error"].get<double>(), 1e-8);
  EXPECT_EQ(pose["lag_s"].get<double>(), s["filter_lag_s"].get<double>());
  // One row per reconstructed instant, beside the plots.
  const std::string csv = read_file(dir / "pose.csv");
  const auto rows = std::count(csv.begin(), csv.end(), '\n') - 1;
  EXPECT_EQ(rows, pose["samples"].get<long>());
  EXPECT_TRUE(std::filesystem::exists(dir / "pose.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "pose.png"));
  std::printf("%s: max angle error %.3f deg (floor %.3f), max displacement error %.4f m (floor %.3f)\n",
              scenario.c_str(), angle, kAngleFloorDeg, displacement, kDisplacementFloorM);
}

TEST(PoseRun, IdealRotationIsWithinTheQuantisationFloor) { expect_within_floor("rotation_60deg_1hz_ideal"); }
TEST(PoseRun, IdealTranslationIsWithinTheQuantisationFloor) { expect_within_floor("translation_0p5m_1hz_ideal"); }

}  // namespace
}  // namespace hil::test
