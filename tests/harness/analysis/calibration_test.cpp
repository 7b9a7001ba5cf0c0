// Calibration analysis on synthetic decoded streams of the rig's calibration schedules: a unit with a
// known transfer (scale errors, misalignment, offsets) must come back as its inverse.
#include "hil/analysis/calibration.hpp"

#include <cmath>
#include <numbers>
#include <fstream>
#include <random>

#include <unistd.h>

#include <gtest/gtest.h>

namespace hil::harness {
namespace {

constexpr double kLagS = 0.0161;
constexpr double kRateHz = 200;

struct Unit {
  Eigen::Matrix3d acc_m, gyro_m;  // measured = M·true + b
  Eigen::Vector3d acc_b, gyro_b;
  double acc_noise = 0, gyro_noise = 0;
  Unit() {
    acc_m << 1.004, 0.0010, -0.0008, 0.0006, 0.997, 0.0012, -0.0011, 0.0009, 1.002;
    gyro_m << 0.99, 0.004, -0.002, 0.001, 1.01, 0.003, -0.003, 0.002, 1.005;
    acc_b << 0.05, -0.03, 0.08;
    gyro_b << 0.01, -0.02, 0.015;
  }
};

DecodedImu decode(const hil::rig::CalibrationSchedule& schedule, const Unit& unit, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  DecodedImu d;
  const int n = static_cast<int>(schedule.duration_s() * kRateHz);
  for (int k = 0; k <= n; ++k) {
    const double t = k / kRateHz;  // motion time
    const auto kin = schedule.at(t);
    const Eigen::Vector3d na(normal(rng), normal(rng), normal(rng)), ng(normal(rng), normal(rng), normal(rng));
    d.t_s.push_back(t + kLagS);  // decoded behind the motion by the filter's lag
    d.acc_m_s2.push_back(unit.acc_m * kin.specific_force_m_s2 + unit.acc_b + unit.acc_noise * na);
    d.gyro_rad_s.push_back(unit.gyro_m * kin.angular_velocity_rad_s + unit.gyro_b + unit.gyro_noise * ng);
  }
  return d;
}

CalibrationResult run(const Unit& unit) {
  const auto faces = hil::rig::CalibrationSchedule::static_faces();
  hil::rig::ConstantRateOptions rates;
  rates.rates_deg_s = {10, 20, 30, 40, 50, 60, 50, 40, 30, 20, 10};  // up then down: hysteresis
  const auto spins = hil::rig::CalibrationSchedule::constant_rates(rates);
  AveragingOptions averaging;
  averaging.lag_s = kLagS;
  auto acc = accelerometer_points(decode(faces, unit, 1), faces.segments(), averaging);
  auto gyro = gyroscope_points(decode(spins, unit, 2), spins.segments(), averaging);
  EXPECT_EQ(acc.size(), 6u);
  EXPECT_GT(gyro.size(), 2u * 11u * 6u);
  return calibrate(std::move(acc), std::move(gyro), {});
}

TEST(Calibration, RecoversAKnownUnitExactlyWithoutNoise) {
  const Unit unit;
  const CalibrationResult r = run(unit);
  EXPECT_LT((r.accelerometer.calibration.matrix - unit.acc_m.inverse()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r.accelerometer.calibration.offset + unit.acc_m.inverse() * unit.acc_b).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r.gyroscope.calibration.matrix - unit.gyro_m.inverse()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r.gyroscope.calibration.offset + unit.gyro_m.inverse() * unit.gyro_b).cwiseAbs().maxCoeff(), 1e-9);
  // The raw crosstalk is the unit's misalignment; calibrated, it is gone.
  EXPECT_NEAR(r.gyroscope_characteristics.crosstalk_raw_pct_fs.x(), 100 * 0.004 / 1.01, 0.02);
  EXPECT_LT(r.gyroscope_characteristics.crosstalk_pct_fs.maxCoeff(), 1e-6);
  EXPECT_LT(r.accelerometer_characteristics.accuracy_pct_fs.maxCoeff(), 1e-8);
  EXPECT_LT(r.gyroscope_characteristics.nonlinearity_pct_fs.maxCoeff(), 1e-8);
}

TEST(Calibration, NoiseAveragesOverTheWindows) {
  Unit unit;
  unit.acc_noise = 0.02;   // m/s², about the paper's e_r through the chain
  unit.gyro_noise = 0.002; // rad/s (0.11 deg/s)
  const CalibrationResult r = run(unit);
  EXPECT_LT((r.gyroscope.calibration.matrix - unit.gyro_m.inverse()).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((r.accelerometer.calibration.matrix - unit.acc_m.inverse()).cwiseAbs().maxCoeff(), 1e-3);
  // Within the paper's 0.3 % fs accuracy with room to spare; noise shows in resolution and hysteresis.
  EXPECT_LT(r.gyroscope_characteristics.accuracy_pct_fs.maxCoeff(), 0.03);
  EXPECT_LT(r.accelerometer_characteristics.accuracy_pct_fs.maxCoeff(), 0.03);
  EXPECT_NEAR(r.gyroscope_characteristics.resolution.x(), 0.002, 0.0005);
  EXPECT_GT(r.gyroscope_characteristics.hysteresis_pct_fs.maxCoeff(), 0);
}

TEST(Calibration, FileRoundTripsAndBadFilesNameTheField) {
  const CalibrationResult r = run(Unit{});
  const auto dir = std::filesystem::temp_directory_path() / ("hil-calibration-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_calibration_file(dir / "calibration.json", r);
  const LoadedCalibration loaded = load_calibration_file(dir / "calibration.json");
  EXPECT_EQ(loaded.gyroscope.matrix, r.gyroscope.calibration.matrix);
  EXPECT_EQ(loaded.accelerometer.offset, r.accelerometer.calibration.offset);
  EXPECT_FALSE(std::filesystem::exists(dir / "calibration.json.partial"));

  auto json = calibration_json(r);
  json["gyroscope"]["matrix"][1] = {1, 2};
  std::ofstream(dir / "bad.json") << json.dump();
  try {
    load_calibration_file(dir / "bad.json");
    FAIL() << "accepted a malformed matrix";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gyroscope.matrix[1]"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "not.json") << "{";
  EXPECT_THROW(load_calibration_file(dir / "not.json"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(Calibration, AWindowWithoutScansIsAnError) {
  const auto faces = hil::rig::CalibrationSchedule::static_faces();
  DecodedImu truncated = decode(faces, Unit{}, 1);
  truncated.t_s.resize(truncated.t_s.size() / 2);
  truncated.acc_m_s2.resize(truncated.t_s.size());
  truncated.gyro_rad_s.resize(truncated.t_s.size());
  AveragingOptions averaging;
  averaging.lag_s = kLagS;
  EXPECT_THROW(accelerometer_points(truncated, faces.segments(), averaging), std::invalid_argument);
}

}  // namespace
}  // namespace hil::harness
