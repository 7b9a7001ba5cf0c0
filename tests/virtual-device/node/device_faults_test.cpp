// The device's faults (docs/fault-injection.md, "Device"), seen where the firmware sees them: in the ADC
// codes of a device node stepped in-process with Configure and DeviceStep frames.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "hil/device/device_node.hpp"
#include "hil/device/fault_schedule.hpp"
#include "hil/run/scenario.hpp"
#include "device_steps.hpp"

namespace {

using hil::v1::Fault;

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";
constexpr int64_t kMs = 1'000'000;
constexpr int64_t kS = 1'000'000'000;
constexpr double kG = 9.80665;
constexpr double kLsbV = 5.0 / 4096;
// Mux inputs of the profiles' channels.
constexpr int kAccX = 0, kAccZ = 2, kGyroX = 3, kGyroY = 4, kTemp = 6;

// The rig's inputs at t: specific force, angular velocity (device frame), ambient temperature.
struct Motion {
  std::function<Eigen::Vector3d(int64_t)> force = [](int64_t) { return Eigen::Vector3d(0, 0, kG); };
  std::function<Eigen::Vector3d(int64_t)> rate = [](int64_t) { return Eigen::Vector3d::Zero(); };
  std::function<double(int64_t)> ambient_c = [](int64_t) { return 25.0; };
};

struct Run {
  hil::v1::Ready ready;
  std::vector<hil::v1::AdcScan> scans;
  std::vector<hil::v1::FaultApplied> records;
  hil::v1::DeviceCounters counters;
  // The code of mux input `mux` of the last scan triggered at or before t_ns.
  uint32_t code_at(int64_t t_ns, int mux) const {
    uint32_t code = 0;
    for (const auto& s : scans) {
      if (s.trigger_t_ns() > t_ns) break;
      code = s.codes(mux);
    }
    return code;
  }
};

hil::v1::Fault make_fault(uint32_t id, Fault::Kind kind, const std::string& target, int64_t start_ns,
                          double value = 0.0) {
  Fault f;
  f.set_id(id);
  f.set_kind(kind);
  f.set_target(target);
  f.set_start_ns(start_ns);
  f.set_value(value);
  return f;
}

// Steps a device node through `seconds` of `motion` in 100-ms quanta with the ADC scanning every
// scan_period_ns, the faults configured.
Run run_device(const std::vector<Fault>& faults, double seconds, const Motion& motion = {},
               const std::string& profile_name = "ideal.yaml", int64_t scan_period_ns = 2 * kMs) {
  auto profile = hil::harness::load_profile(kProfiles / profile_name);
  profile.set_thermal_time_constant_s(0);  // the unit is at the ambient: temperature faults read plainly
  hil::device::DeviceNode node;
  hil::v1::Configure configure;
  *configure.mutable_device()->mutable_profile() = profile;
  configure.mutable_device()->set_seed(7);
  for (const auto& f : faults) *configure.add_injected_faults() = f;
  Run run;
  run.ready = node.configure(configure).ready();
  const int64_t step_ns = profile.analog_step_ns(), quantum_ns = 100 * kMs;
  int64_t next_sample_ns = 0;
  for (int64_t t = 0; t < static_cast<int64_t>(seconds * 1e9); t += quantum_ns) {
    hil::v1::Frame frame = hil::test::device_step(t, quantum_ns, step_ns, next_sample_ns, [&](int64_t t_ns) {
      return hil::test::RigSample{motion.force(t_ns), motion.rate(t_ns), motion.ambient_c(t_ns)};
    });
    if (t == 0) {
      auto* adc = frame.mutable_device_step()->mutable_firmware()->add_adc_config();
      adc->set_enabled(true);
      adc->set_scan_period_ns(scan_period_ns);
    }
    const auto out = node.step(frame).device_output();
    for (const auto& s : out.scans()) run.scans.push_back(s);
    for (const auto& r : out.faults_applied()) run.records.push_back(r);
    run.counters = out.counters();
  }
  return run;
}

// The fault-free codes of the ideal profile for the still unit at 25 °C: 1 g on acc_z, mid-scale elsewhere.
constexpr uint32_t kMidCode = 2048;
constexpr uint32_t kOneGCode = 2867;  // floor((2.5 + 10 · 0.1 V) / 5 V · 4096)
constexpr uint32_t kHighRailCode = 4055;  // floor(4.95 / 5 · 4096)

// ---------------------------------------------------------------------------------------------
// ADC, in the RTL

TEST(DeviceFaults, StuckSarBitShowsInEveryCodeOfEveryChannelFromItsTimeOn) {
  const int64_t start_ns = 1 * kS + 300'500;  // between two scans
  const auto golden = run_device({}, 2.0);
  const auto faulty = run_device({[&] {
                                   auto f = make_fault(3, Fault::KIND_ADC_SAR_BIT_STUCK_1, "adc", start_ns);
                                   f.set_bit(3);
                                   return f;
                                 }()},
                                 2.0);
  ASSERT_EQ(golden.scans.size(), faulty.scans.size());
  size_t after = 0;
  for (size_t n = 0; n < golden.scans.size(); ++n) {
    const auto& g = golden.scans[n];
    const auto& s = faulty.scans[n];
    for (int mux = 0; mux < 7; ++mux) {
      if (s.trigger_t_ns() < start_ns) {
        EXPECT_EQ(s.codes(mux), g.codes(mux)) << "before the fault, scan " << n;
      } else {
        EXPECT_EQ(s.codes(mux) & 0x8u, 0x8u) << "scan " << n << " mux " << mux;
        // Bit 3 is 0 in the fault-free codes (2048; 2867 = 0b1011'0011'0011): every code changed.
        EXPECT_NE(s.codes(mux), g.codes(mux)) << "scan " << n << " mux " << mux;
      }
    }
    if (s.trigger_t_ns() >= start_ns) ++after;
  }
  EXPECT_GT(after, 300u);
  // The stuck bit steers the search: 2.5 V fails the first trial 0x808 and ends at 0x7FF; 3.5 V at 0xB2F.
  EXPECT_EQ(faulty.code_at(1500 * kMs, kAccX), 2047u);
  EXPECT_EQ(faulty.code_at(1500 * kMs, kAccZ), 2863u);
  ASSERT_EQ(faulty.records.size(), 1u);
  const auto& r = faulty.records[0];
  EXPECT_EQ(r.id(), 3u);
  EXPECT_EQ(r.t_ns(), 1 * kS + 301'000);  // the first ADC clock edge (1 MHz) at or after the start
  EXPECT_EQ(r.location(), "SAR bit 3");
  EXPECT_EQ(r.old_value(), 0);
  EXPECT_EQ(r.new_value(), 1);
  EXPECT_NE(r.what().find("SAR result bit 3 stuck at 1"), std::string::npos) << r.what();
  EXPECT_FALSE(r.ended());
}

TEST(DeviceFaults, SarBitStuckAtZeroClearsTheBit) {
  auto f = make_fault(0, Fault::KIND_ADC_SAR_BIT_STUCK_0, "adc", 500 * kMs);
  f.set_bit(11);
  const auto run = run_device({f}, 1.0);
  for (const auto& s : run.scans) {
    if (s.trigger_t_ns() < 500 * kMs) continue;
    for (int mux = 0; mux < 7; ++mux) EXPECT_LT(s.codes(mux), 2048u);
  }
  // Bit 11 forced to 0 while the search keeps the others it can: mid-scale reads just below it.
  EXPECT_EQ(run.code_at(900 * kMs, kAccX), 2047u);
  EXPECT_EQ(run.code_at(400 * kMs, kAccX), kMidCode);
  ASSERT_EQ(run.records.size(), 1u);
  EXPECT_EQ(run.records[0].old_value(), 1);  // bit 11 of the last code before it
  EXPECT_EQ(run.records[0].new_value(), 0);
}

TEST(DeviceFaults, ComparatorOffsetAndReferenceDropShiftTheCodes) {
  const auto offset = run_device({make_fault(0, Fault::KIND_ADC_COMPARATOR_OFFSET, "adc", 200 * kMs, 10 * kLsbV)}, 0.5);
  EXPECT_EQ(offset.code_at(100 * kMs, kAccX), kMidCode);
  EXPECT_EQ(offset.code_at(400 * kMs, kAccX), kMidCode - 10);
  EXPECT_EQ(offset.code_at(400 * kMs, kAccZ), kOneGCode - 10);
  const auto drop = run_device({make_fault(0, Fault::KIND_ADC_REFERENCE_DROP, "adc", 200 * kMs, 0.5)}, 0.5);
  EXPECT_EQ(drop.code_at(400 * kMs, kAccX), 2275u);  // floor(2.5 / 4.5 · 4096)
  EXPECT_EQ(drop.code_at(400 * kMs, kAccZ), 3185u);  // floor(3.5 / 4.5 · 4096)
  ASSERT_EQ(drop.records.size(), 1u);
  EXPECT_EQ(drop.records[0].location(), "ADC reference");
}

TEST(DeviceFaults, NoEndOfConversionStopsTheScansAndTheNextOneReportsTheOverrun) {
  auto f = make_fault(0, Fault::KIND_ADC_NO_END_OF_CONVERSION, "adc", 500 * kMs + 1'000);
  f.set_duration_ns(200 * kMs);
  const auto run = run_device({f}, 1.0);
  const auto golden = run_device({}, 1.0);
  size_t in_window = 0;
  const hil::v1::AdcScan* first_after = nullptr;
  for (const auto& s : run.scans) {
    if (s.done_t_ns() > 500 * kMs && s.done_t_ns() < 700 * kMs) ++in_window;
    if (first_after == nullptr && s.done_t_ns() >= 700 * kMs) first_after = &s;
  }
  EXPECT_EQ(in_window, 0u) << "no end of sequence while conversions do not end";
  ASSERT_NE(first_after, nullptr);
  // The scan triggered at 500 ms was held in its first channel; it ends when the fault does, with the
  // triggers it missed reported as its overrun, and the timer's next trigger starts a clean scan.
  EXPECT_EQ(first_after->trigger_t_ns(), 500 * kMs);
  EXPECT_TRUE(first_after->overrun());
  EXPECT_GE(first_after->done_t_ns(), 700 * kMs);
  EXPECT_EQ(run.counters.adc_overruns(), 1u);
  EXPECT_EQ(golden.counters.adc_overruns(), 0u);
  EXPECT_EQ(run.scans.size(), golden.scans.size() - 100);  // 2-ms scans: the 100 of the window
  EXPECT_FALSE(run.scans.back().overrun());
  ASSERT_EQ(run.records.size(), 2u);
  EXPECT_EQ(run.records[0].t_ns(), 500 * kMs + 1'000);
  EXPECT_TRUE(run.records[1].ended());
  EXPECT_EQ(run.records[1].t_ns(), 700 * kMs + 1'000);
  EXPECT_EQ(run.records[1].activations(), 1u);

  // Permanent: the firmware never hears from the ADC again.
  const auto stuck = run_device({make_fault(0, Fault::KIND_ADC_NO_END_OF_CONVERSION, "adc", 300 * kMs)}, 1.0);
  EXPECT_LT(stuck.scans.back().done_t_ns(), 300 * kMs + 100'000);
}

// ---------------------------------------------------------------------------------------------
// Analog chain

TEST(DeviceFaults, ShortedAmplifierReadsZeroOrFullScale) {
  const auto ground = run_device({make_fault(0, Fault::KIND_AMPLIFIER_SHORT_TO_GROUND, "gyro_y", 500 * kMs)}, 1.0);
  const auto supply = run_device({make_fault(0, Fault::KIND_AMPLIFIER_SHORT_TO_SUPPLY, "gyro_y", 500 * kMs)}, 1.0);
  EXPECT_EQ(ground.code_at(400 * kMs, kGyroY), kMidCode);
  EXPECT_EQ(ground.code_at(900 * kMs, kGyroY), 0u);
  EXPECT_EQ(supply.code_at(900 * kMs, kGyroY), 4095u);
  // Only its own chain.
  EXPECT_EQ(ground.code_at(900 * kMs, kGyroX), kMidCode);
  EXPECT_EQ(supply.code_at(900 * kMs, kAccZ), kOneGCode);
  ASSERT_EQ(ground.records.size(), 1u);
  EXPECT_EQ(ground.records[0].t_ns(), 500 * kMs);
  EXPECT_EQ(ground.records[0].location(), "gyro_y amplifier");
  EXPECT_EQ(ground.records[0].what(), "output shorted to ground: 0 V (was 2.5 V)");
}

TEST(DeviceFaults, OpenAmplifierInputRailsHigh) {
  const auto run = run_device({make_fault(0, Fault::KIND_AMPLIFIER_OPEN_INPUT, "acc_x", 500 * kMs)}, 1.0);
  EXPECT_EQ(run.code_at(900 * kMs, kAccX), kHighRailCode);
  EXPECT_GT(run.counters.saturated_by_channel(kAccX), 4000u);
}

TEST(DeviceFaults, AmplifierOffsetStepShiftsTheCodeByGainTimesOffset) {
  const auto run = run_device({make_fault(0, Fault::KIND_AMPLIFIER_OFFSET_STEP, "acc_x", 500 * kMs, 0.01)}, 1.0);
  // + G · 10 mV = 0.1 V = 81.92 LSB: 2.6 V reads floor(2129.92).
  EXPECT_EQ(run.code_at(900 * kMs, kAccX), 2129u);
  EXPECT_EQ(run.code_at(400 * kMs, kAccX), kMidCode);
}

// The time from a 1-m/s²... step of acc_x's input at t_step to half the code change.
double half_rise_ms(const Run& run, int64_t t_step_ns, uint32_t from, uint32_t to) {
  const uint32_t half = (from + to) / 2;
  for (const auto& s : run.scans) {
    if (s.trigger_t_ns() >= t_step_ns && s.codes(kAccX) >= half) return static_cast<double>(s.trigger_t_ns() - t_step_ns) / 1e6;
  }
  return -1;
}

TEST(DeviceFaults, CutoffShiftSlowsTheStepResponseAndKeepsTheOutputContinuous) {
  Motion motion;
  const int64_t t_step_ns = 1 * kS;
  motion.force = [=](int64_t t) { return Eigen::Vector3d(t >= t_step_ns ? 5.0 : 0.0, 0, kG); };
  const auto golden = run_device({}, 1.6, motion, "ideal.yaml", 250'000);
  const auto shifted = run_device({make_fault(0, Fault::KIND_FILTER_CUTOFF_SHIFT, "acc_x", 500 * kMs, 4.0)}, 1.6,
                                  motion, "ideal.yaml", 250'000);
  const uint32_t to = golden.code_at(1590 * kMs, kAccX);
  EXPECT_EQ(shifted.code_at(1590 * kMs, kAccX), to) << "DC gain 1 either way";
  const double nominal_ms = half_rise_ms(golden, t_step_ns, kMidCode, to);
  const double slow_ms = half_rise_ms(shifted, t_step_ns, kMidCode, to);
  // Capacitors × 4: cut-off ÷ 4, every time of the response × 4 (the 250-µs scans round it).
  EXPECT_NEAR(slow_ms / nominal_ms, 4.0, 0.1) << nominal_ms << " ms vs " << slow_ms << " ms";
  // A steady output does not jump when the cell's parts change under it.
  for (const auto& s : shifted.scans) {
    if (s.trigger_t_ns() < t_step_ns) EXPECT_EQ(s.codes(kAccX), kMidCode);
  }
  ASSERT_EQ(shifted.records.size(), 1u);
  EXPECT_EQ(shifted.records[0].what(), "capacitors × 4: cut-off 14 Hz → 3.5 Hz");
}

// ---------------------------------------------------------------------------------------------
// Sensors

TEST(DeviceFaults, StuckAtGivesAConstantCodeOfThatValueOnANoisyChain) {
  // The paper's profile: noise, offsets and ADC errors. Stuck at 1 rad/s from 0.5 s on.
  const auto golden = run_device({}, 1.5, {}, "paper.yaml");
  const auto run = run_device({make_fault(0, Fault::KIND_SENSOR_STUCK_AT, "gyro_y", 500 * kMs, 1.0)}, 1.5, {}, "paper.yaml");
  std::vector<uint32_t> before, after;
  for (const auto& s : golden.scans) before.push_back(s.codes(kGyroY));
  for (const auto& s : run.scans) {
    if (s.trigger_t_ns() > 800 * kMs) after.push_back(s.codes(kGyroY));
  }
  EXPECT_NE(*std::min_element(before.begin(), before.end()), *std::max_element(before.begin(), before.end()));
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(*std::min_element(after.begin(), after.end()), *std::max_element(after.begin(), after.end()));
  // 1 rad/s at 0.67 mV/(deg/s), G = 10: 0.3839 V above mid-scale, within the trial's errors: amplifier
  // offset ≤ 4.1 LSB, ADC offset ≤ 2, gain error ≤ 4.7 (2e-3 of 2362), INL bow ≤ 1.
  const double expected = (2.5 + 10 * 0.67e-3 * 180 / std::numbers::pi) / kLsbV;
  EXPECT_NEAR(after.front(), expected, 12);
  ASSERT_EQ(run.records.size(), 1u);
  EXPECT_EQ(run.records[0].location(), "gyro_y sensor");
  EXPECT_EQ(run.records[0].what().rfind("stuck at 1 rad/s (read ", 0), 0u) << run.records[0].what();
}

TEST(DeviceFaults, StuckLastHoldsTheReadingOfTheFaultsStart) {
  Motion motion;
  motion.rate = [](int64_t t) { return Eigen::Vector3d(0, std::sin(2 * std::numbers::pi * 1e-9 * t), 0); };
  const auto golden = run_device({}, 1.5, motion);
  const auto run = run_device({make_fault(0, Fault::KIND_SENSOR_STUCK_LAST, "gyro_y", 1250 * kMs)}, 1.5, motion);
  // sin at 1.25 s is 1 rad/s: the held reading.
  const uint32_t held = run.code_at(1490 * kMs, kGyroY);
  EXPECT_EQ(run.code_at(1450 * kMs, kGyroY), held);
  EXPECT_NEAR(held, golden.code_at(1260 * kMs, kGyroY), 3);  // the filter's lag, a few codes
  EXPECT_NE(golden.code_at(1490 * kMs, kGyroY), held);
  ASSERT_EQ(run.records.size(), 1u);
  EXPECT_EQ(run.records[0].what().rfind("stuck at its last reading, 1 rad/s", 0), 0u) << run.records[0].what();
}

TEST(DeviceFaults, SensorOffsetStepDriftAndGainChangeMoveTheCodesAsExpected) {
  const double s_v = 0.67e-3 * 180 / std::numbers::pi;  // gyro V per rad/s
  const auto step = run_device({make_fault(0, Fault::KIND_SENSOR_OFFSET_STEP, "gyro_y", 200 * kMs, 0.5)}, 0.8);
  EXPECT_EQ(step.code_at(700 * kMs, kGyroY), static_cast<uint32_t>(std::floor((2.5 + 10 * s_v * 0.5) / kLsbV)));

  auto drift = make_fault(0, Fault::KIND_SENSOR_OFFSET_DRIFT, "gyro_y", 200 * kMs);
  drift.set_rate_per_s(1.0);
  const auto drifted = run_device({drift}, 1.0);
  // A ramp of 1 rad/s per s: 10 · S / LSB codes per second once the filter follows it.
  const double slope = (static_cast<double>(drifted.code_at(900 * kMs, kGyroY)) - drifted.code_at(500 * kMs, kGyroY)) / 0.4;
  EXPECT_NEAR(slope, 10 * s_v / kLsbV, 4);

  const auto gain = run_device({make_fault(0, Fault::KIND_SENSOR_GAIN_CHANGE, "acc_z", 200 * kMs, 0.5)}, 0.8);
  EXPECT_EQ(gain.code_at(700 * kMs, kAccZ), 2457u);  // 0.5 g's worth: floor(3.0 / 5 · 4096)
}

TEST(DeviceFaults, NoiseBurstHasItsRmsAndComesFromTheFaultsOwnStream) {
  auto burst = make_fault(0, Fault::KIND_SENSOR_NOISE_BURST, "acc_x", 500 * kMs, 0.1);
  burst.set_duration_ns(3 * kS);
  burst.set_draw_seed(42);
  const auto run = run_device({burst}, 4.0, {}, "ideal.yaml", 5 * kMs);
  double sum = 0, sum_sq = 0;
  int n = 0;
  for (const auto& s : run.scans) {
    if (s.trigger_t_ns() < 600 * kMs || s.trigger_t_ns() > 3400 * kMs) continue;
    const double d = static_cast<double>(s.codes(kAccX)) - kMidCode;
    sum += d;
    sum_sq += d * d;
    ++n;
  }
  const double rms_lsb = std::sqrt(sum_sq / n - (sum / n) * (sum / n));
  // 0.1 m/s² in band at 0.1 V/g and G = 10: 10.2 mV, 8.35 LSB (2.8 s of a 15.5-Hz band: ±15 %).
  EXPECT_NEAR(rms_lsb, 10 * 0.1 / kG * 0.1 / kLsbV, 0.2 * 8.35);
  EXPECT_EQ(run.code_at(3900 * kMs, kAccX), kMidCode) << "the burst ended";
  ASSERT_EQ(run.records.size(), 2u);
  EXPECT_TRUE(run.records[1].ended());
  EXPECT_EQ(run.records[1].t_ns(), 3500 * kMs);
  // Its own stream: the same seed gives the same codes, another seed others.
  const auto again = run_device({burst}, 1.0, {}, "ideal.yaml", 5 * kMs);
  burst.set_draw_seed(43);
  const auto other = run_device({burst}, 1.0, {}, "ideal.yaml", 5 * kMs);
  EXPECT_EQ(again.code_at(900 * kMs, kAccX), run.code_at(900 * kMs, kAccX));
  int differ = 0;
  for (size_t i = 0; i < other.scans.size(); ++i) differ += other.scans[i].codes(kAccX) != again.scans[i].codes(kAccX);
  EXPECT_GT(differ, 50);
}

TEST(DeviceFaults, DisconnectedSensorReadsItsBiasOrARailAsTheCircuitDoes) {
  Motion motion;
  motion.force = [](int64_t) { return Eigen::Vector3d(5.0, 0, kG); };
  const auto acc = run_device({make_fault(0, Fault::KIND_SENSOR_DISCONNECTED, "acc_x", 500 * kMs)}, 1.0, motion);
  EXPECT_NE(acc.code_at(400 * kMs, kAccX), kMidCode);
  // The accelerometer's null is the divider's mid reference: it reads 0 m/s² whatever the motion.
  EXPECT_EQ(acc.code_at(900 * kMs, kAccX), kMidCode);
  // The gyro's reference is its 1.35-V null: 2.5 V there is +11.5 V at the output, the high rail.
  const auto gyro = run_device({make_fault(0, Fault::KIND_SENSOR_DISCONNECTED, "gyro_x", 500 * kMs)}, 1.0);
  EXPECT_EQ(gyro.code_at(900 * kMs, kGyroX), kHighRailCode);
}

// ---------------------------------------------------------------------------------------------
// Thermal sensor

TEST(DeviceFaults, ThermalStuckOpenAndOffset) {
  Motion warming;
  warming.ambient_c = [](int64_t t) { return 25.0 + 10.0 * static_cast<double>(t) * 1e-9; };  // 10 °C per s
  const auto golden = run_device({}, 1.0, warming);
  const auto stuck = run_device({make_fault(0, Fault::KIND_THERMAL_STUCK, "temp", 500 * kMs)}, 1.0, warming);
  EXPECT_EQ(stuck.code_at(950 * kMs, kTemp), stuck.code_at(600 * kMs, kTemp));
  EXPECT_EQ(stuck.code_at(950 * kMs, kTemp), 2457u);  // 30 °C at 0.5 s: 2.5 + 10 · 0.05 V = 3.0 V
  EXPECT_GT(golden.code_at(950 * kMs, kTemp), golden.code_at(500 * kMs, kTemp) + 300);  // 4.5 °C: 368 codes

  // Open: the bias resistor pulls the node to 5 V, the amplifier to its high rail.
  const auto open = run_device({make_fault(0, Fault::KIND_THERMAL_OPEN, "temp", 500 * kMs)}, 1.0);
  EXPECT_EQ(open.code_at(900 * kMs, kTemp), kHighRailCode);
  EXPECT_EQ(open.records.at(0).location(), "temp LM335");

  // + 2 °C: 10 mV/K × G = 0.2 V, 163.84 LSB.
  const auto offset = run_device({make_fault(0, Fault::KIND_THERMAL_OFFSET, "temp", 500 * kMs, 2.0)}, 1.0);
  EXPECT_EQ(offset.code_at(900 * kMs, kTemp), kMidCode + 163);
}

// ---------------------------------------------------------------------------------------------
// Windows, confirmations, rejections

TEST(DeviceFaults, TransientEndsAndTheChainReturnsToTheFaultFreeCodes) {
  // On the noisy profile: the chain's own noise stream keeps running under the fault.
  auto f = make_fault(5, Fault::KIND_SENSOR_STUCK_AT, "acc_x", 400 * kMs, 3.0);
  f.set_duration_ns(200 * kMs);
  const auto golden = run_device({}, 2.0, {}, "paper.yaml");
  const auto run = run_device({f}, 2.0, {}, "paper.yaml");
  ASSERT_EQ(run.records.size(), 2u);
  EXPECT_EQ(run.records[0].t_ns(), 400 * kMs);
  EXPECT_FALSE(run.records[0].ended());
  EXPECT_EQ(run.records[1].id(), 5u);
  EXPECT_TRUE(run.records[1].ended());
  EXPECT_EQ(run.records[1].t_ns(), 600 * kMs);
  EXPECT_EQ(run.records[1].activations(), 1u);
  EXPECT_EQ(run.records[1].location(), "acc_x sensor");
  EXPECT_NE(run.code_at(500 * kMs, kAccX), golden.code_at(500 * kMs, kAccX));
  for (size_t n = 0; n < run.scans.size(); ++n) {
    if (run.scans[n].trigger_t_ns() >= 1500 * kMs) EXPECT_EQ(run.scans[n].codes(kAccX), golden.scans[n].codes(kAccX));
    if (run.scans[n].trigger_t_ns() < 400 * kMs) EXPECT_EQ(run.scans[n].codes(kAccX), golden.scans[n].codes(kAccX));
  }
}

TEST(DeviceFaults, IntermittentFaultIsActiveForItsDutyOfEachPeriod) {
  // SAR bit 0 stuck at 1 for 30 % of every 100 ms, for 0.5 s: five activations.
  auto f = make_fault(1, Fault::KIND_ADC_SAR_BIT_STUCK_1, "adc", 200 * kMs);
  f.set_duration_ns(500 * kMs);
  f.set_period_ns(100 * kMs);
  f.set_duty(0.3);
  const auto run = run_device({f}, 1.0, {}, "ideal.yaml", 1 * kMs);
  for (const auto& s : run.scans) {
    const int64_t t = s.trigger_t_ns();
    const bool active = hil::device::fault_window_active(f, t) && hil::device::fault_window_active(f, s.done_t_ns());
    const bool inactive = !hil::device::fault_window_active(f, t) && !hil::device::fault_window_active(f, s.done_t_ns());
    if (active) EXPECT_EQ(s.codes(kAccX), 2047u) << t;  // 0x7FF: bit 0 set, the search steered by it
    if (inactive) EXPECT_EQ(s.codes(kAccX), kMidCode) << t;
  }
  ASSERT_EQ(run.records.size(), 2u);
  EXPECT_EQ(run.records[0].t_ns(), 200 * kMs);
  EXPECT_TRUE(run.records[1].ended());
  EXPECT_EQ(run.records[1].activations(), 5u);
  EXPECT_EQ(run.records[1].t_ns(), 630 * kMs);  // the last activation: 600 ms + 30 ms
}

TEST(FaultWindow, ActiveAndNextChangeFollowTheContract) {
  Fault f;
  f.set_start_ns(1000);
  f.set_duration_ns(1000);
  f.set_period_ns(300);
  f.set_duty(0.5);
  std::vector<int64_t> changes;
  for (int64_t t = hil::device::next_fault_window_change_ns(f, 0); t != hil::device::kNeverNs;
       t = hil::device::next_fault_window_change_ns(f, t)) {
    changes.push_back(t);
  }
  EXPECT_EQ(changes, (std::vector<int64_t>{1000, 1150, 1300, 1450, 1600, 1750, 1900, 2000}));
  for (int64_t t = 0; t < 2200; ++t) {
    const bool expected = t >= 1000 && t < 2000 && (t - 1000) % 300 < 150;
    ASSERT_EQ(hil::device::fault_window_active(f, t), expected) << t;
  }
  EXPECT_NE(hil::device::fault_window_error([] { Fault g; g.set_period_ns(10); g.set_duty(1.5); return g; }()), "");
}

TEST(DeviceFaults, RejectsTargetsTheDeviceDoesNotHaveAndIgnoresOtherNodesKinds) {
  auto bit = make_fault(1, Fault::KIND_ADC_SAR_BIT_STUCK_0, "adc", 0);
  bit.set_bit(12);
  const std::vector<Fault> faults = {
      make_fault(0, Fault::KIND_SENSOR_STUCK_AT, "gyro_w", 0, 1.0),
      bit,
      make_fault(2, Fault::KIND_THERMAL_OPEN, "gyro_x", 0),
      make_fault(3, Fault::KIND_ADC_REFERENCE_DROP, "gyro_x", 0, 0.1),
      make_fault(4, Fault::KIND_BROWN_OUT, "mcu", 100 * kMs),      // the firmware node's
      make_fault(5, Fault::KIND_RADIO_FADE, "uplink", 100 * kMs),  // the harness's
      make_fault(6, Fault::KIND_FILTER_CUTOFF_SHIFT, "acc_x", 0, 0.0),
  };
  const auto run = run_device(faults, 0.3);
  std::vector<uint32_t> ids;
  for (const auto& r : run.ready.rejected_faults()) ids.push_back(r.id());
  EXPECT_EQ(ids, (std::vector<uint32_t>{0, 1, 2, 3, 6}));
  EXPECT_NE(run.ready.rejected_faults(0).reason().find("'gyro_w' is not a channel"), std::string::npos)
      << run.ready.rejected_faults(0).reason();
  EXPECT_NE(run.ready.rejected_faults(1).reason().find("bit 12"), std::string::npos);
  EXPECT_NE(run.ready.rejected_faults(2).reason().find("not a thermal channel"), std::string::npos);
  EXPECT_TRUE(run.records.empty());
}

TEST(DeviceFaults, FaultsOfOtherNodesLeaveTheDeviceBitIdentical) {
  const auto golden = run_device({}, 1.0, {}, "paper.yaml");
  const auto run = run_device({make_fault(0, Fault::KIND_BROWN_OUT, "mcu", 100 * kMs),
                               make_fault(1, Fault::KIND_AMPLIFIER_SHORT_TO_GROUND, "gyro_z", 300 * kMs)},
                              1.0, {}, "paper.yaml");
  ASSERT_EQ(golden.scans.size(), run.scans.size());
  for (size_t n = 0; n < golden.scans.size(); ++n) {
    for (int mux = 0; mux < 7; ++mux) {
      if (mux == 5) continue;  // gyro_z: the shorted chain
      ASSERT_EQ(golden.scans[n].codes(mux), run.scans[n].codes(mux)) << n << " " << mux;
    }
  }
}

}  // namespace
