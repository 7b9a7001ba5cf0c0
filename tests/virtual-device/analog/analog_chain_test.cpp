// One analog chain: DC transfer, sensor range, rails, DAC trim, noise level, determinism, nominal
// conversion, parameter validation.
#include "hil/device/analog_chain.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "hil/v1/frames.pb.h"

namespace hil::device {
namespace {

// Test properties keep their digits (std::to_string would print small errors as 0.000000).
std::string sci(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6e", value);
  return text;
}

// Test values only (the device's profiles live elsewhere): a 5 V unit, mid-scale at 2.5 V.
hil::v1::DeviceProfile test_profile(std::int64_t step_ns = 100'000) {
  hil::v1::DeviceProfile p;
  p.set_name("analog-test");
  p.set_supply_v(5.0);
  p.set_amplifier_gain(10.0);
  p.set_amplifier_output_mid_v(2.5);
  p.set_amplifier_rail_low_v(0.05);
  p.set_amplifier_rail_high_v(4.95);
  p.set_filter_cutoff_hz(14.0);
  p.set_filter_q(1.0 / std::numbers::sqrt2);
  p.set_analog_step_ns(step_ns);
  p.set_adc_reference_v(5.0);
  p.set_adc_bits(12);
  return p;
}

// An accelerometer axis: 10 mV/(m/s²) around a 2.5 V null, ±2 g, e_r = 1e-2 m/s² (paper II.E).
hil::v1::AnalogChannel test_accelerometer() {
  hil::v1::AnalogChannel c;
  c.set_name("acc_x");
  c.set_kind(hil::v1::CHANNEL_KIND_ACCELEROMETER);
  c.set_axis(hil::v1::AXIS_X);
  c.set_mux_input(0);
  c.set_sensitivity_v_per_unit(0.01);
  c.set_null_v(2.5);
  c.set_input_at_null(0.0);
  c.set_noise_rms_unit(1e-2);
  c.set_amplifier_reference_v(2.5);
  c.set_dac_channel(0);
  c.set_range_min_unit(-19.6);
  c.set_range_max_unit(19.6);
  return c;
}

// The LM335: 10 mV/K, 2.98 V at 25 °C.
hil::v1::AnalogChannel test_thermal() {
  hil::v1::AnalogChannel c;
  c.set_name("temp");
  c.set_kind(hil::v1::CHANNEL_KIND_THERMAL);
  c.set_mux_input(6);
  c.set_sensitivity_v_per_unit(0.01);
  c.set_null_v(2.98);
  c.set_input_at_null(25.0);
  c.set_noise_rms_unit(0.0);
  c.set_amplifier_reference_v(2.98);
  c.set_dac_channel(-1);
  c.set_range_min_unit(-40.0);
  c.set_range_max_unit(100.0);
  return c;
}

hil::v1::AnalogChannel noiseless(hil::v1::AnalogChannel c) {
  c.set_noise_rms_unit(0.0);
  return c;
}

double expected_dc_v(const hil::v1::AnalogChannel& c, const hil::v1::DeviceProfile& p, double input, double trim_v) {
  const double clamped = std::clamp(input, c.range_min_unit(), c.range_max_unit());
  const double sensor = c.null_v() + c.sensitivity_v_per_unit() * (clamped - c.input_at_null());
  const double amp = p.amplifier_output_mid_v() + p.amplifier_gain() * (sensor - (c.amplifier_reference_v() + trim_v));
  return std::clamp(amp, p.amplifier_rail_low_v(), p.amplifier_rail_high_v());
}

TEST(AnalogChain, DcTransferMatchesTheFormula) {
  const auto profile = test_profile();
  for (const auto& channel : {noiseless(test_accelerometer()), test_thermal()}) {
    AnalogChain chain(channel, profile, 1);
    for (double trim_v : {0.0, 0.05, -0.12}) {
      chain.set_dac_trim_v(trim_v);
      for (double input : {-15.0, -2.0, 0.0, 0.5, 9.81, 18.0, 25.0, 40.0, 60.0}) {
        const double expected = expected_dc_v(channel, profile, input, trim_v);
        chain.reset_steady(input);
        EXPECT_NEAR(chain.output_v(), expected, 1e-12);
        EXPECT_NEAR(chain.dc_output_v(input), expected, 1e-12);
        double y = 0.0;
        for (int k = 0; k < 1000; ++k) y = chain.step(input);
        EXPECT_NEAR(y, expected, 1e-12) << channel.name() << " input " << input << " trim " << trim_v;
      }
    }
  }
}

TEST(AnalogChain, StepInputSettlesToTheDcTransfer) {
  const auto profile = test_profile();
  AnalogChain chain(noiseless(test_accelerometer()), profile, 1);
  chain.reset_steady(0.0);
  double y = 0.0;
  for (int k = 0; k < 30'000; ++k) y = chain.step(9.81);  // 3 s
  EXPECT_NEAR(y, expected_dc_v(test_accelerometer(), profile, 9.81, 0.0), 1e-12);
  EXPECT_EQ(chain.steps(), 30'000U);
}

TEST(AnalogChain, SensorRangeClampsBeforeTheAmplifier) {
  auto channel = noiseless(test_accelerometer());
  channel.set_range_min_unit(-5.0);
  channel.set_range_max_unit(5.0);
  AnalogChain chain(channel, test_profile(), 1);
  EXPECT_DOUBLE_EQ(chain.sensor_v(50.0), chain.sensor_v(5.0));
  EXPECT_DOUBLE_EQ(chain.sensor_v(-50.0), chain.sensor_v(-5.0));
  chain.reset_steady(0.0);
  double y = 0.0;
  for (int k = 0; k < 20'000; ++k) y = chain.step(50.0);
  EXPECT_NEAR(y, 2.5 + 10.0 * 0.01 * 5.0, 1e-12);
  EXPECT_EQ(chain.saturated_steps(), 0U);  // the sensor saturated, the amplifier did not
  EXPECT_EQ(chain.over_range_steps(), 20'000U);
  for (int k = 0; k < 1'000; ++k) chain.step(-5.0);  // at the range's end, not beyond it
  EXPECT_EQ(chain.over_range_steps(), 20'000U);
  for (int k = 0; k < 3'000; ++k) chain.step(-5.001);
  EXPECT_EQ(chain.over_range_steps(), 23'000U);
}

TEST(AnalogChain, RailsClipAndAreCounted) {
  const auto profile = test_profile();
  auto channel = noiseless(test_accelerometer());
  channel.set_range_min_unit(-100.0);
  channel.set_range_max_unit(100.0);
  AnalogChain chain(channel, profile, 1);
  chain.reset_steady(0.0);
  // 30 m/s² -> 2.5 + 10 * 0.3 = 5.5 V: beyond the 4.95 V rail.
  double y = 0.0;
  for (int k = 0; k < 20'000; ++k) y = chain.step(30.0);
  EXPECT_EQ(chain.saturated_steps(), 20'000U);
  EXPECT_EQ(chain.over_range_steps(), 0U);  // the amplifier clipped, the sensor did not
  EXPECT_NEAR(y, profile.amplifier_rail_high_v(), 1e-12);
  for (int k = 0; k < 5'000; ++k) chain.step(10.0);
  EXPECT_EQ(chain.saturated_steps(), 20'000U);
  for (int k = 0; k < 20'000; ++k) y = chain.step(-30.0);
  EXPECT_EQ(chain.saturated_steps(), 40'000U);
  EXPECT_NEAR(y, profile.amplifier_rail_low_v(), 1e-12);
  EXPECT_EQ(chain.steps(), 45'000U);
  // At exactly the rail the output is not clipped.
  EXPECT_DOUBLE_EQ(chain.amplifier_v(2.5 + (4.95 - 2.5) / 10.0), 4.95);
}

TEST(AnalogChain, DacTrimMovesTheAmplifierReference) {
  const auto profile = test_profile();
  AnalogChain chain(noiseless(test_accelerometer()), profile, 1);
  chain.reset_steady(3.0);
  const double before = chain.output_v();
  chain.set_dac_trim_v(0.04);
  EXPECT_DOUBLE_EQ(chain.dac_trim_v(), 0.04);
  EXPECT_DOUBLE_EQ(chain.output_v(), before);  // takes effect from the next step
  double y = 0.0;
  for (int k = 0; k < 20'000; ++k) y = chain.step(3.0);
  EXPECT_NEAR(y - before, -10.0 * 0.04, 1e-12);
  // A trim that cancels a sensor offset brings the output back to mid-scale.
  auto offset = noiseless(test_accelerometer());
  offset.set_null_v(2.5 + 0.07);
  AnalogChain trimmed(offset, profile, 1);
  trimmed.set_dac_trim_v(0.07);
  trimmed.reset_steady(0.0);
  EXPECT_NEAR(trimmed.output_v(), profile.amplifier_output_mid_v(), 1e-12);
}

struct NoiseRun {
  double rms_v;
  double mean_v;
};

NoiseRun run_noise(std::int64_t step_ns, double seconds, std::uint64_t seed) {
  const auto profile = test_profile(step_ns);
  AnalogChain chain(test_accelerometer(), profile, seed);
  chain.reset_steady(0.0);
  const double dc = chain.output_v();
  const long settle = std::lround(1.0 / chain.filter().step_s());
  const long steps = std::lround(seconds / chain.filter().step_s());
  for (long k = 0; k < settle; ++k) chain.step(0.0);
  double sum = 0.0;
  double sum_sq = 0.0;
  for (long k = 0; k < steps; ++k) {
    const double d = chain.step(0.0) - dc;
    sum += d;
    sum_sq += d * d;
  }
  EXPECT_EQ(chain.saturated_steps(), 0U);
  return {std::sqrt(sum_sq / steps), sum / steps};
}

// e_r is the in-band RMS: after the filter the noise is e_r * sensitivity * G whatever the step.
TEST(AnalogChain, FilteredNoiseRmsIsTheInBandFigureAtAnyStep) {
  const auto channel = test_accelerometer();
  const double expected_v = channel.noise_rms_unit() * channel.sensitivity_v_per_unit() * 10.0;
  for (std::int64_t step_ns : {std::int64_t{100'000}, std::int64_t{50'000}}) {
    const NoiseRun run = run_noise(step_ns, 300.0, 77);
    const double ratio = run.rms_v / expected_v;
    std::printf("step %lld ns: filtered noise %.4e V RMS, expected %.4e V, ratio %.4f, mean %+.2e V\n",
                static_cast<long long>(step_ns), run.rms_v, expected_v, ratio, run.mean_v);
    RecordProperty("noise_ratio_" + std::to_string(step_ns) + "ns", sci(ratio));
    EXPECT_NEAR(ratio, 1.0, 0.05) << step_ns;
  }
}

TEST(AnalogChain, PerStepNoiseScalesWithTheSquareRootOfTheStepRate) {
  const AnalogChain at_10k(test_accelerometer(), test_profile(100'000), 1);
  const AnalogChain at_20k(test_accelerometer(), test_profile(50'000), 1);
  EXPECT_NEAR(at_20k.noise_sigma_per_step_v() / at_10k.noise_sigma_per_step_v(), std::numbers::sqrt2, 1e-12);
  // sigma = e_r S sqrt(fs / (2 ENBW)), ENBW = fc (π/4) / sin(π/4).
  const double enbw_hz = 14.0 * (std::numbers::pi / 4.0) / std::sin(std::numbers::pi / 4.0);
  EXPECT_NEAR(at_10k.noise_sigma_per_step_v(), 1e-2 * 0.01 * std::sqrt(10'000.0 / (2.0 * enbw_hz)), 1e-15);
  EXPECT_EQ(AnalogChain(test_thermal(), test_profile(), 1).noise_sigma_per_step_v(), 0.0);
}

std::vector<std::uint64_t> output_bits(const hil::v1::AnalogChannel& channel, std::uint64_t seed, int steps) {
  AnalogChain chain(channel, test_profile(), seed);
  chain.reset_steady(0.0);
  std::vector<std::uint64_t> bits;
  bits.reserve(steps);
  for (int k = 0; k < steps; ++k) bits.push_back(std::bit_cast<std::uint64_t>(chain.step(std::sin(k * 1e-3))));
  return bits;
}

TEST(AnalogChain, SameSeedSameBitsOtherSeedOrChannelOtherBits) {
  const auto acc_x = test_accelerometer();
  auto acc_y = test_accelerometer();
  acc_y.set_name("acc_y");
  acc_y.set_mux_input(1);
  const auto a = output_bits(acc_x, 2024, 20'000);
  EXPECT_EQ(a, output_bits(acc_x, 2024, 20'000));
  const auto other_seed = output_bits(acc_x, 2025, 20'000);
  const auto other_channel = output_bits(acc_y, 2024, 20'000);
  int same_seed_matches = 0;
  int same_channel_matches = 0;
  for (int k = 1; k < 20'000; ++k) {
    same_seed_matches += a[k] == other_seed[k];
    same_channel_matches += a[k] == other_channel[k];
  }
  EXPECT_EQ(same_seed_matches, 0);
  EXPECT_EQ(same_channel_matches, 0);
}

// Pinned: a change to the noise, the chain or the filter arithmetic changes every seeded run.
TEST(AnalogChain, OutputSequenceHashIsPinned) {
  std::uint64_t hash = 0;
  for (std::uint64_t b : output_bits(test_accelerometer(), 42, 10'000)) hash = hash * 31 + b;
  RecordProperty("output_hash", std::to_string(hash));
  EXPECT_EQ(hash, 0xb123b5ccc6ff470bULL);
}

TEST(NominalConversion, InvertsTheChainAtDcWithinHalfAnLsb) {
  const auto profile = test_profile();
  for (const auto& channel : {noiseless(test_accelerometer()), test_thermal()}) {
    const NominalConversion conversion(channel, profile);
    AnalogChain chain(channel, profile, 1);
    EXPECT_EQ(conversion.code_count(), 4096U);
    EXPECT_DOUBLE_EQ(conversion.lsb_v(), 5.0 / 4096.0);
    for (double trim_v : {0.0, 0.03}) {
      chain.set_dac_trim_v(trim_v);
      double worst_lsb = 0.0;
      const double lo = channel.kind() == hil::v1::CHANNEL_KIND_THERMAL ? 5.0 : -19.0;
      const double hi = channel.kind() == hil::v1::CHANNEL_KIND_THERMAL ? 45.0 : 19.0;
      for (int i = 0; i <= 10'000; ++i) {
        const double input = lo + (hi - lo) * i / 10'000.0;
        chain.reset_steady(input);
        const double v = chain.output_v();
        ASSERT_GT(v, profile.amplifier_rail_low_v());
        ASSERT_LT(v, profile.amplifier_rail_high_v());
        // An ideal 12-bit quantiser: code = floor(V / LSB).
        const auto code = static_cast<std::uint32_t>(std::floor(v / conversion.lsb_v()));
        const double decoded = conversion.code_to_unit(code, trim_v);
        worst_lsb = std::max(worst_lsb, std::abs(decoded - input) / conversion.lsb_unit());
        EXPECT_NEAR(conversion.unit_to_adc_v(input, trim_v), v, 1e-12);
        EXPECT_NEAR(conversion.adc_v_to_unit(v, trim_v), input, 1e-9);
      }
      EXPECT_LE(worst_lsb, 0.5 + 1e-9) << channel.name();
      RecordProperty("worst_lsb_" + channel.name(), sci(worst_lsb));
    }
    EXPECT_THROW(conversion.code_to_adc_v(4096), std::out_of_range);
    EXPECT_DOUBLE_EQ(conversion.code_to_adc_v(0), 0.5 * 5.0 / 4096.0);
  }
}

TEST(NominalConversion, LsbInInputUnits) {
  const NominalConversion conversion(test_accelerometer(), test_profile());
  // 5 V / 4096 at the ADC, / (G * S) = 0.1 V per m/s².
  EXPECT_DOUBLE_EQ(conversion.lsb_unit(), 5.0 / 4096.0 / 0.1);
  EXPECT_NEAR(conversion.code_to_unit(2048) - conversion.code_to_unit(2047), conversion.lsb_unit(), 1e-12);
}

std::string construction_error(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile) {
  try {
    AnalogChain chain(channel, profile, 1);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(AnalogChain, BadParametersThrowWithTheFieldName) {
  struct Case {
    std::string expected;
    std::function<void(hil::v1::AnalogChannel&, hil::v1::DeviceProfile&)> spoil;
  };
  const std::vector<Case> cases = {
      {"channel acc_x: sensitivity_v_per_unit must be", [](auto& c, auto&) { c.set_sensitivity_v_per_unit(0.0); }},
      {"channel acc_x: sensitivity_v_per_unit must be", [](auto& c, auto&) { c.set_sensitivity_v_per_unit(-0.01); }},
      {"channel acc_x: null_v must be finite", [](auto& c, auto&) { c.set_null_v(NAN); }},
      {"channel acc_x: input_at_null must be finite", [](auto& c, auto&) { c.set_input_at_null(INFINITY); }},
      {"channel acc_x: noise_rms_unit must be", [](auto& c, auto&) { c.set_noise_rms_unit(-1e-3); }},
      {"channel acc_x: amplifier_reference_v must be finite", [](auto& c, auto&) { c.set_amplifier_reference_v(NAN); }},
      {"channel acc_x: range_max_unit must be >", [](auto& c, auto&) { c.set_range_max_unit(-20.0); }},
      {"channel acc_x: range_min_unit must be finite", [](auto& c, auto&) { c.set_range_min_unit(-INFINITY); }},
      {"channel at mux input 0: name must not be empty", [](auto& c, auto&) { c.set_name(""); }},
      {"channel acc_x: profile amplifier_gain must be", [](auto&, auto& p) { p.set_amplifier_gain(0.0); }},
      {"channel acc_x: profile amplifier_rail_high_v must be >", [](auto&, auto& p) { p.set_amplifier_rail_high_v(0.0); }},
      {"channel acc_x: profile amplifier_output_mid_v must be within the rails",
       [](auto&, auto& p) { p.set_amplifier_output_mid_v(6.0); }},
      {"channel acc_x: profile analog_step_ns must be", [](auto&, auto& p) { p.set_analog_step_ns(0); }},
      {"channel acc_x: profile analog_step_ns must be", [](auto&, auto& p) { p.set_analog_step_ns(1'000'000); }},
      {"channel acc_x: profile filter_cutoff_hz must be", [](auto&, auto& p) { p.set_filter_cutoff_hz(0.0); }},
      {"channel acc_x: profile filter_cutoff_hz must be <=", [](auto&, auto& p) { p.set_filter_cutoff_hz(500.0); }},
      {"channel acc_x: profile filter_q must be", [](auto&, auto& p) { p.set_filter_q(0.0); }},
  };
  for (const Case& c : cases) {
    auto channel = test_accelerometer();
    auto profile = test_profile();
    c.spoil(channel, profile);
    const std::string message = construction_error(channel, profile);
    EXPECT_EQ(message.rfind(c.expected, 0), 0U) << "expected \"" << c.expected << "\", got \"" << message << "\"";
  }
  EXPECT_EQ(construction_error(test_accelerometer(), test_profile()), "(no exception)");

  auto profile = test_profile();
  profile.set_adc_bits(0);
  try {
    NominalConversion(test_accelerometer(), profile);
    ADD_FAILURE() << "adc_bits 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("channel acc_x: profile adc_bits"), std::string::npos) << e.what();
  }
  profile = test_profile();
  profile.set_adc_reference_v(-5.0);
  EXPECT_THROW(NominalConversion(test_accelerometer(), profile), std::invalid_argument);

  AnalogChain chain(test_accelerometer(), test_profile(), 1);
  EXPECT_THROW(chain.step(NAN), std::invalid_argument);
  EXPECT_THROW(chain.reset_steady(INFINITY), std::invalid_argument);
  EXPECT_THROW(chain.set_dac_trim_v(NAN), std::invalid_argument);
}

// Not a pass/fail figure (machines differ): the cost of a device's seven noisy chains.
TEST(AnalogChain, StepCostIsRecorded) {
  const auto profile = test_profile();
  std::vector<AnalogChain> chains;
  for (std::uint32_t mux = 0; mux < 7; ++mux) {
    auto channel = test_accelerometer();
    channel.set_name("ch" + std::to_string(mux));
    channel.set_mux_input(mux);
    chains.emplace_back(channel, profile, 9);
  }
  constexpr long kSteps = 1'000'000;  // 100 simulated seconds
  double sink = 0.0;
  // Processor time, not wall time: the figure should not depend on what else the machine runs.
  const std::clock_t start = std::clock();
  for (long k = 0; k < kSteps; ++k) {
    const double input = (k & 1023) * 1e-3;
    for (auto& chain : chains) sink += chain.step(input);
  }
  const double seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
  const double ns_per_step = seconds * 1e9 / (kSteps * 7.0);
  const double real_time_factor = (kSteps * 1e-4) / seconds;
  std::printf("chain step: %.2f ns; seven chains at 10 kHz run %.0fx real time (sink %g)\n", ns_per_step,
              real_time_factor, sink);
  RecordProperty("ns_per_chain_step", sci(ns_per_step));
  RecordProperty("seven_chains_real_time_factor", sci(real_time_factor));
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace hil::device
