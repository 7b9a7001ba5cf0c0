// The device's thermal behaviour through its node: the unit's temperature lags the ambient, a heated
// gyro's null drifts, and the DAC trim of its amplifier reference keeps a drifting gyro off the rails.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hil/device/device_node.hpp"
#include "hil/run/scenario.hpp"
#include "device_steps.hpp"

namespace {

constexpr double kDeg = std::numbers::pi / 180;
const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";

// Steps a device node directly (inputs inline, no transport) through `seconds` of a gyro_z rate sine
// at a constant ambient temperature; returns the last DeviceOutput.
hil::v1::DeviceOutput run_device(hil::v1::DeviceProfile profile, double ambient_c, double seconds,
                                 int dac_code_gyro_z, double rate_amplitude_deg_s) {
  hil::device::DeviceNode node;
  hil::v1::Configure configure;
  *configure.mutable_device()->mutable_profile() = profile;
  configure.mutable_device()->set_seed(1);
  node.configure(configure);
  const int64_t step_ns = profile.analog_step_ns(), quantum_ns = 100'000'000;
  hil::v1::DeviceOutput last;
  int64_t next_sample_ns = 0;
  for (int64_t t = 0; t < static_cast<int64_t>(seconds * 1e9); t += quantum_ns) {
    hil::v1::Frame frame = hil::test::device_step(t, quantum_ns, step_ns, next_sample_ns, [&](int64_t t_ns) {
      const double w = rate_amplitude_deg_s * kDeg * std::sin(2 * std::numbers::pi * 1e-9 * static_cast<double>(t_ns));
      return hil::test::RigSample{Eigen::Vector3d(0, 0, 9.80665), Eigen::Vector3d(0, 0, w), ambient_c};
    });
    auto* step = frame.mutable_device_step();
    if (t == 0) {
      auto* adc = step->mutable_firmware()->add_adc_config();
      adc->set_enabled(true);
      adc->set_scan_period_ns(5'000'000);
      auto* dac = step->mutable_firmware()->add_dac();
      dac->set_channel(2);
      dac->set_code(static_cast<uint32_t>(dac_code_gyro_z));
    }
    last = node.step(frame).device_output();
  }
  return last;
}

hil::v1::DeviceProfile gyro_only_drift_profile() {
  auto profile = hil::harness::load_profile(kProfiles / "ideal.yaml");
  // The paper's nominal null drift (II.E: 5 mV/°C, i.e. 4.5 deg/s/°C) on gyro_z, nothing else.
  profile.mutable_channels(5)->set_thermal_drift_unit_per_c(4.5 * kDeg);
  return profile;
}

TEST(DeviceThermal, UnitTemperatureLagsTheAmbientWithItsTimeConstant) {
  auto profile = hil::harness::load_profile(kProfiles / "ideal.yaml");
  profile.set_thermal_time_constant_s(10.0);
  // Powered up at 25 °C, the ambient then jumps: emulate by a profile self-heating step instead is not
  // possible mid-run, so check the steady start and the lag law on a ramp of the ambient.
  hil::device::DeviceNode node;
  hil::v1::Configure configure;
  *configure.mutable_device()->mutable_profile() = profile;
  node.configure(configure);
  const int64_t step_ns = profile.analog_step_ns();
  int64_t next = 0;
  double last_unit_c = 0;
  for (int64_t t = 0; t < 20'000'000'000LL; t += 1'000'000'000LL) {
    const hil::v1::Frame frame = hil::test::device_step(t, 1'000'000'000LL, step_ns, next, [](int64_t t_ns) {
      // No force, no rate; a 10 °C step just after power-up.
      return hil::test::RigSample{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), t_ns == 0 ? 25.0 : 35.0};
    });
    last_unit_c = node.step(frame).device_output().counters().unit_temperature_c();
    if (t == 9'000'000'000LL) {
      // After one time constant (10 s): 1 - 1/e of the step.
      EXPECT_NEAR(last_unit_c, 25.0 + 10.0 * (1 - std::exp(-1.0)), 0.01);
    }
  }
  EXPECT_NEAR(last_unit_c, 25.0 + 10.0 * (1 - std::exp(-2.0)), 0.01);
}

TEST(DeviceThermal, HeatedGyroSaturatesWithoutDacNullingAndNotWithIt) {
  const auto profile = gyro_only_drift_profile();
  const double heat_c = 40.0;  // 65 °C: the null has moved by 4.5 × 40 = 180 deg/s
  constexpr int kGyroZ = 5;
  auto saturated = [](const hil::v1::DeviceOutput& out) { return out.counters().saturated_by_channel(kGyroZ); };
  // At 25 °C a 280 deg/s sine stays inside the rails.
  EXPECT_EQ(saturated(run_device(profile, 25.0, 2.0, 128, 280)), 0u);
  // Heated, the same motion drives the amplifier into its rail.
  const auto hot = run_device(profile, 25.0 + heat_c, 2.0, 128, 280);
  EXPECT_GT(saturated(hot), 1000u);
  // The DAC moves the amplifier reference onto the drifted null: code = 128 + offset / (span / 256).
  const auto& gyro = profile.channels(5);
  const double offset_v = gyro.sensitivity_v_per_unit() * gyro.thermal_drift_unit_per_c() * heat_c;
  const int code = 128 + static_cast<int>(std::lround(offset_v / (profile.dac_trim_span_v() / 256.0)));
  ASSERT_LT(code, 256) << "the trim span must cover this drift";
  EXPECT_EQ(saturated(run_device(profile, 25.0 + heat_c, 2.0, code, 280)), 0u);
}

}  // namespace
