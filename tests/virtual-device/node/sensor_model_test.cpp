// Per-trial sensor errors (paper II.E): drawn within their ranges, from the seed alone, and applied as
// input = (1 + γ)(a · v) + offset + e0 (T − 25 °C).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hil/device/sensor_model.hpp"

namespace {

using hil::device::SensorModel;
constexpr double kDeg = std::numbers::pi / 180;

hil::v1::AnalogChannel gyro_z() {
  hil::v1::AnalogChannel c;
  c.set_name("gyro_z");
  c.set_kind(hil::v1::CHANNEL_KIND_GYROSCOPE);
  c.set_axis(hil::v1::AXIS_Z);
  c.set_mux_input(5);
  c.set_sensitivity_error_range(1e-3);
  c.set_misalignment_range_rad(0.06 * kDeg);
  c.set_offset_range_unit(0.01);
  c.set_thermal_offset_range_unit_per_c(5 * kDeg);
  return c;
}

TEST(SensorModel, WithoutErrorRangesItSensesTheTruthExactly) {
  auto c = gyro_z();
  c.set_sensitivity_error_range(0);
  c.set_misalignment_range_rad(0);
  c.set_offset_range_unit(0);
  c.set_thermal_offset_range_unit_per_c(0);
  const SensorModel s(c, 42);
  const Eigen::Vector3d v(0.3, -0.2, 1.234);
  EXPECT_EQ(s.input(v, 31.0), 1.234);  // bit for bit: the ideal profile changes nothing
}

TEST(SensorModel, DrawsStayWithinTheirRanges) {
  const auto c = gyro_z();
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const SensorModel model(c, seed);
    const auto& e = model.errors();
    EXPECT_LE(std::abs(e.sensitivity_error()), 1e-3);
    EXPECT_LE(std::abs(e.offset_unit()), 0.01);
    EXPECT_LE(e.misalignment_rad(), 0.06 * kDeg);
    EXPECT_LE(std::abs(e.thermal_offset_unit_per_c()), 5 * kDeg);
    const Eigen::Vector3d axis(e.sensitive_axis(0), e.sensitive_axis(1), e.sensitive_axis(2));
    EXPECT_NEAR(axis.norm(), 1.0, 1e-15);
    EXPECT_NEAR(std::acos(std::min(1.0, axis.z())), e.misalignment_rad(), 1e-9);
  }
}

TEST(SensorModel, DrawsCoverTheirRanges) {
  // Uniform in [-r, r]: over many trials the extremes come near both ends.
  double lo = 1, hi = -1;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    const double g = SensorModel(gyro_z(), seed).errors().sensitivity_error() / 1e-3;
    lo = std::min(lo, g);
    hi = std::max(hi, g);
  }
  EXPECT_LT(lo, -0.99);
  EXPECT_GT(hi, 0.99);
}

TEST(SensorModel, TheSeedAloneDecides) {
  const auto a = SensorModel(gyro_z(), 7).errors(), b = SensorModel(gyro_z(), 7).errors();
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  EXPECT_NE(a.sensitivity_error(), SensorModel(gyro_z(), 8).errors().sensitivity_error());
  // Another mux input is another stream: two sensors of one device do not share their draws.
  auto other = gyro_z();
  other.set_mux_input(4);
  EXPECT_NE(a.sensitivity_error(), SensorModel(other, 7).errors().sensitivity_error());
}

TEST(SensorModel, AppliesTheModel) {
  const SensorModel s(gyro_z(), 3);
  const auto& e = s.errors();
  const Eigen::Vector3d axis(e.sensitive_axis(0), e.sensitive_axis(1), e.sensitive_axis(2));
  const Eigen::Vector3d v(0.5, 0.25, 2.0);
  const double expected = (1 + e.sensitivity_error()) * axis.dot(v) + e.offset_unit() +
                          e.thermal_offset_unit_per_c() * (27.0 - 25.0);
  EXPECT_NEAR(s.input(v, 27.0), expected, 1e-15);
}

TEST(SensorModel, NegativeRangeNamesTheField) {
  auto c = gyro_z();
  c.set_offset_range_unit(-1);
  try {
    SensorModel s(c, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("channels.gyro_z.offset_range"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

TEST(SensorModel, LeverArmAddsTheCentripetalAndTangentialTerms) {
  hil::v1::AnalogChannel c;
  c.set_name("acc_x");
  c.set_kind(hil::v1::CHANNEL_KIND_ACCELEROMETER);
  c.set_axis(hil::v1::AXIS_X);
  for (double v : {0.02, 0.0, 0.0}) c.add_position_m(v);  // 2 cm out along x
  const hil::device::SensorModel s(c, 1);
  // A constant spin about z at ω: the centripetal term -ω² r points back to the axis.
  const double omega = 3.0;
  const Eigen::Vector3d f = s.at_position(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, omega), Eigen::Vector3d::Zero());
  EXPECT_NEAR(f.x(), -omega * omega * 0.02, 1e-15);
  EXPECT_NEAR(s.sensed(f, 25.0), -omega * omega * 0.02, 1e-15);
  // An angular acceleration about z adds the tangential α r along y.
  const Eigen::Vector3d g = s.at_position(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 5.0));
  EXPECT_NEAR(g.y(), 5.0 * 0.02, 1e-15);
}

TEST(SensorModel, CrossAxisSensitivityRespondsToPerpendicularInputs) {
  hil::v1::AnalogChannel c;
  c.set_name("gyro_z");
  c.set_kind(hil::v1::CHANNEL_KIND_GYROSCOPE);
  c.set_axis(hil::v1::AXIS_Z);
  c.set_cross_axis_range(0.02);
  const hil::device::SensorModel s(c, 4);
  ASSERT_EQ(s.errors().cross_axis_size(), 2);
  const double k1 = s.errors().cross_axis(0), k2 = s.errors().cross_axis(1);
  EXPECT_LE(std::abs(k1), 0.02);
  const double perpendicular = std::abs(s.sensed(Eigen::Vector3d(1, 0, 0), 25)) + std::abs(s.sensed(Eigen::Vector3d(0, 1, 0), 25));
  EXPECT_NEAR(perpendicular, std::abs(k1) + std::abs(k2), 1e-12);
}

TEST(SensorModel, Eq6DriftLawGivesThePapersSlopeAt20C) {
  hil::v1::AnalogChannel c;
  c.set_name("gyro_x");
  c.set_kind(hil::v1::CHANNEL_KIND_GYROSCOPE);
  c.set_axis(hil::v1::AXIS_X);
  c.set_thermal_drift_law(hil::v1::THERMAL_DRIFT_LAW_EQ6);
  const hil::device::SensorModel s(c, 1);
  EXPECT_EQ(s.offset(25.0), 0.0);
  // d(offset)/dT at 20 °C: TD(20) = 4.9 deg/s/°C (III.B).
  const double slope_deg_s = (s.offset(20.001) - s.offset(19.999)) / 0.002 * 180 / std::numbers::pi;
  EXPECT_NEAR(slope_deg_s, 0.2 * 20 + 0.002 * 400 + 0.000012 * 8000, 1e-6);
  EXPECT_NEAR(slope_deg_s, 4.9, 0.01);
}

}  // namespace
