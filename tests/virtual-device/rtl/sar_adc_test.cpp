// The SAR ADC: Verilated RTL plus the C++ analog half, driven on virtual time.
#include "hil/device/sar_adc.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using hil::device::SarAdc;

constexpr double kVref_v = 5.0;
constexpr double kLsb_v = kVref_v / 4096.0;
constexpr int64_t kPeriod_ns = 1000;  // 1 MHz default clock
constexpr int64_t kCyclesPerScan = 7 * 14;

SarAdc::Params default_params() { return SarAdc::Params{}; }

// Triggers one scan at t_ns and runs until it must be done; returns the scans completed.
std::vector<SarAdc::Scan> scan_once(SarAdc& adc, int64_t t_ns, const SarAdc::InputFn& input) {
  std::vector<SarAdc::Scan> completed;
  adc.run_until(t_ns, input, completed);
  adc.trigger(t_ns);
  adc.run_until(t_ns + adc.scan_duration_ns() + adc.clock_period_ns(), input, completed);
  return completed;
}

// Converts seven DC voltages (one per mux input) in a single scan.
SarAdc::Scan convert_dc(const std::array<double, 7>& volts) {
  SarAdc adc(default_params());
  auto input = [&](unsigned mux, int64_t) { return volts.at(mux); };
  auto scans = scan_once(adc, 10'000, input);
  EXPECT_EQ(scans.size(), 1u);
  return scans.empty() ? SarAdc::Scan{} : scans.front();
}

void expect_same_scan(const SarAdc::Scan& a, const SarAdc::Scan& b) {
  EXPECT_EQ(a.trigger_t_ns, b.trigger_t_ns);
  EXPECT_EQ(a.done_t_ns, b.done_t_ns);
  EXPECT_EQ(a.codes, b.codes);
  EXPECT_EQ(a.sample_t_ns, b.sample_t_ns);
  EXPECT_EQ(a.overrun, b.overrun);
}

TEST(SarAdcIdealCode, EndsMidScaleAndNan) {
  EXPECT_EQ(SarAdc::ideal_code(0.0, kVref_v), 0);
  EXPECT_EQ(SarAdc::ideal_code(-0.001, kVref_v), 0);
  EXPECT_EQ(SarAdc::ideal_code(kLsb_v, kVref_v), 1);
  EXPECT_EQ(SarAdc::ideal_code(kLsb_v * 0.999, kVref_v), 0);
  EXPECT_EQ(SarAdc::ideal_code(kVref_v / 2, kVref_v), 2048);
  EXPECT_EQ(SarAdc::ideal_code(kVref_v / 2 - 1e-9, kVref_v), 2047);
  EXPECT_EQ(SarAdc::ideal_code(kVref_v - 1.5 * kLsb_v, kVref_v), 4094);
  EXPECT_EQ(SarAdc::ideal_code(kVref_v - 0.5 * kLsb_v, kVref_v), 4095);
  EXPECT_EQ(SarAdc::ideal_code(kVref_v, kVref_v), 4095);
  EXPECT_EQ(SarAdc::ideal_code(kVref_v + 3.0, kVref_v), 4095);
  EXPECT_EQ(SarAdc::ideal_code(std::nan(""), kVref_v), 0);
  EXPECT_EQ(SarAdc::ideal_code(std::numeric_limits<double>::infinity(), kVref_v), 4095);
}

TEST(SarAdc, DcCodesAtBothEndsAndMidScale) {
  const std::array<double, 7> volts = {
      0.0,                       // bottom
      -0.05,                     // slightly negative: clipped to 0
      kVref_v - 0.5 * kLsb_v,    // just below Vref: full scale
      kVref_v + 0.7,             // above Vref: clipped to full scale
      kVref_v / 2,               // mid-scale
      kLsb_v,                    // first threshold
      kVref_v - 1.5 * kLsb_v,    // one below full scale
  };
  const SarAdc::Scan scan = convert_dc(volts);
  EXPECT_EQ(scan.codes[0], 0);
  EXPECT_EQ(scan.codes[1], 0);
  EXPECT_EQ(scan.codes[2], 4095);
  EXPECT_EQ(scan.codes[3], 4095);
  EXPECT_EQ(scan.codes[4], 2048);
  EXPECT_EQ(scan.codes[5], 1);
  EXPECT_EQ(scan.codes[6], 4094);
  EXPECT_FALSE(scan.overrun);
}

TEST(SarAdc, SweepMatchesIdealCode) {
  // Every threshold, a hair below every threshold, mid-LSB points, out-of-range values and
  // pseudo-random values, seven per scan on one long-running ADC.
  std::vector<double> volts;
  for (int k = 0; k <= 4096; ++k) {
    const double threshold_v = k * kLsb_v;
    volts.push_back(threshold_v);
    volts.push_back(std::nextafter(threshold_v, -1.0));
    volts.push_back(threshold_v + 0.5 * kLsb_v);
  }
  std::mt19937_64 rng(20240601);
  std::uniform_real_distribution<double> spread_v(-0.2, kVref_v + 0.2);
  for (int i = 0; i < 2000; ++i) volts.push_back(spread_v(rng));
  while (volts.size() % 7 != 0) volts.push_back(kVref_v / 3);

  SarAdc adc(default_params());
  constexpr int64_t kScanPeriod_ns = 200'000;
  size_t scan_index = 0;
  auto input = [&](unsigned mux, int64_t) { return volts.at(scan_index * 7 + mux); };
  std::vector<SarAdc::Scan> completed;
  const size_t scan_count = volts.size() / 7;
  for (scan_index = 0; scan_index < scan_count; ++scan_index) {
    const int64_t t_ns = static_cast<int64_t>(scan_index + 1) * kScanPeriod_ns;
    adc.run_until(t_ns, input, completed);
    adc.trigger(t_ns);
    adc.run_until(t_ns + kScanPeriod_ns / 2, input, completed);
    ASSERT_EQ(completed.size(), scan_index + 1);
  }
  size_t mismatches = 0;
  for (size_t n = 0; n < scan_count; ++n) {
    for (unsigned mux = 0; mux < 7; ++mux) {
      const double v = volts[n * 7 + mux];
      if (completed[n].codes[mux] != SarAdc::ideal_code(v, kVref_v)) {
        ++mismatches;
        ADD_FAILURE() << "v=" << v << " code=" << completed[n].codes[mux]
                      << " ideal=" << SarAdc::ideal_code(v, kVref_v);
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
  // Each scan clocks its trigger edge plus 98 cycles up to and including the scan_done edge.
  EXPECT_EQ(adc.clock_cycles(), scan_count * (kCyclesPerScan + 1));
}

TEST(SarAdc, ChannelsComeBackInMuxOrderWithTheirOwnInputs) {
  SarAdc adc(default_params());
  std::vector<unsigned> call_order;
  auto input = [&](unsigned mux, int64_t) {
    call_order.push_back(mux);
    return 0.3 + 0.65 * mux;  // distinct per input
  };
  const auto scans = scan_once(adc, 5'000'000, input);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(call_order, (std::vector<unsigned>{0, 1, 2, 3, 4, 5, 6}));
  for (unsigned mux = 0; mux < 7; ++mux) {
    EXPECT_EQ(scans[0].codes[mux], SarAdc::ideal_code(0.3 + 0.65 * mux, kVref_v)) << mux;
  }
}

TEST(SarAdc, CycleCountAndScanDurationAsDocumented) {
  SarAdc adc(default_params());
  EXPECT_EQ(adc.clock_period_ns(), kPeriod_ns);
  EXPECT_EQ(adc.scan_duration_ns(), kCyclesPerScan * kPeriod_ns);  // 98 us at 1 MHz
  auto input = [](unsigned, int64_t) { return 1.0; };
  std::vector<SarAdc::Scan> completed;

  const int64_t trigger_ns = 1'000'000;  // on the clock grid: seen at this very edge
  adc.run_until(trigger_ns, input, completed);
  EXPECT_EQ(adc.clock_cycles(), 0u);
  adc.trigger(trigger_ns);
  EXPECT_TRUE(adc.busy());
  const int64_t done_ns = trigger_ns + adc.scan_duration_ns();
  adc.run_until(done_ns - 1, input, completed);
  EXPECT_TRUE(completed.empty());
  EXPECT_TRUE(adc.busy());
  EXPECT_EQ(adc.clock_cycles(), static_cast<uint64_t>(kCyclesPerScan));  // edges 0..97
  adc.run_until(done_ns, input, completed);                                // includes the edge at t
  ASSERT_EQ(completed.size(), 1u);
  EXPECT_FALSE(adc.busy());
  EXPECT_EQ(adc.clock_cycles(), static_cast<uint64_t>(kCyclesPerScan + 1));
  EXPECT_EQ(completed[0].trigger_t_ns, trigger_ns);
  EXPECT_EQ(completed[0].done_t_ns, done_ns);

  // Off the grid: the trigger waits for the next rising edge.
  const int64_t late_trigger_ns = 2'000'300;
  const int64_t seen_edge_ns = 2'001'000;
  adc.run_until(late_trigger_ns, input, completed);
  adc.trigger(late_trigger_ns);
  adc.run_until(late_trigger_ns + 200'000, input, completed);
  ASSERT_EQ(completed.size(), 2u);
  EXPECT_EQ(completed[1].trigger_t_ns, late_trigger_ns);
  EXPECT_EQ(completed[1].done_t_ns, seen_edge_ns + kCyclesPerScan * kPeriod_ns);
}

TEST(SarAdc, FewerChannelsShortenTheScan) {
  SarAdc::Params params;
  params.channels = 3;
  SarAdc adc(params);
  EXPECT_EQ(adc.scan_duration_ns(), 3 * 14 * kPeriod_ns);
  auto input = [](unsigned mux, int64_t) { return 1.0 + mux; };
  const auto scans = scan_once(adc, 0, input);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].done_t_ns, 3 * 14 * kPeriod_ns);
  for (unsigned mux = 0; mux < 3; ++mux) {
    EXPECT_EQ(scans[0].codes[mux], SarAdc::ideal_code(1.0 + mux, kVref_v));
  }
  for (unsigned mux = 3; mux < 7; ++mux) EXPECT_EQ(scans[0].codes[mux], 0);
}

TEST(SarAdc, SampleAndHoldInstantsAsDocumented) {
  SarAdc adc(default_params());
  std::vector<int64_t> call_times_ns;
  // A ramp: the code shows which instant was held.
  auto input = [&](unsigned, int64_t t_ns) {
    call_times_ns.push_back(t_ns);
    return static_cast<double>(t_ns - 3'000'000) * 1e-5;  // 10 mV per us after the trigger
  };
  const int64_t trigger_ns = 3'000'000;
  const auto scans = scan_once(adc, trigger_ns, input);
  ASSERT_EQ(scans.size(), 1u);
  ASSERT_EQ(call_times_ns.size(), 7u);  // once per channel: the value is held while converting
  for (unsigned c = 0; c < 7; ++c) {
    const int64_t expected_ns = trigger_ns + (14 * c + 2) * kPeriod_ns;
    EXPECT_EQ(scans[0].sample_t_ns[c], expected_ns) << c;
    EXPECT_EQ(call_times_ns[c], expected_ns) << c;
    EXPECT_EQ(scans[0].codes[c],
              SarAdc::ideal_code(static_cast<double>(expected_ns - trigger_ns) * 1e-5, kVref_v));
  }
}

TEST(SarAdc, TriggerWhileBusySetsOverrunWithoutCorruptingTheScan) {
  auto input = [](unsigned mux, int64_t t_ns) {
    return 2.5 + 2.0 * std::sin(1e-5 * static_cast<double>(t_ns) + mux);
  };
  const int64_t trigger_ns = 1'000'000;

  SarAdc reference(default_params());
  const auto clean = scan_once(reference, trigger_ns, input);
  ASSERT_EQ(clean.size(), 1u);
  EXPECT_FALSE(clean[0].overrun);

  SarAdc adc(default_params());
  std::vector<SarAdc::Scan> completed;
  adc.run_until(trigger_ns, input, completed);
  adc.trigger(trigger_ns);
  for (const int64_t extra_ns : {trigger_ns + 1'000, trigger_ns + 50'500, trigger_ns + 97'000}) {
    adc.run_until(extra_ns, input, completed);
    ASSERT_TRUE(adc.busy());
    adc.trigger(extra_ns);  // ignored by the RTL
  }
  adc.run_until(trigger_ns + 500'000, input, completed);
  ASSERT_EQ(completed.size(), 1u);  // no scan was started by the extra triggers
  EXPECT_TRUE(completed[0].overrun);
  EXPECT_EQ(completed[0].codes, clean[0].codes);
  EXPECT_EQ(completed[0].sample_t_ns, clean[0].sample_t_ns);
  EXPECT_EQ(completed[0].done_t_ns, clean[0].done_t_ns);
  EXPECT_EQ(adc.clock_cycles(), reference.clock_cycles());

  // Reported once, then cleared: the next scan is clean.
  const auto next = scan_once(adc, 2'000'000, input);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_FALSE(next[0].overrun);
}

TEST(SarAdc, TriggerOnTheScanDoneEdgeStartsTheNextScanOneEdgeLater) {
  // run_until(t) has already clocked the edge at t (the scan_done edge), so a trigger at t is
  // seen at the following edge, where the controller is idle again.
  SarAdc adc(default_params());
  auto input = [](unsigned, int64_t) { return 1.0; };
  std::vector<SarAdc::Scan> completed;
  adc.run_until(0, input, completed);
  adc.trigger(0);
  const int64_t done_ns = adc.scan_duration_ns();
  adc.run_until(done_ns, input, completed);
  ASSERT_EQ(completed.size(), 1u);
  adc.trigger(done_ns);
  adc.run_until(done_ns + 200'000, input, completed);
  ASSERT_EQ(completed.size(), 2u);
  EXPECT_FALSE(completed[0].overrun);
  EXPECT_FALSE(completed[1].overrun);
  EXPECT_EQ(completed[1].sample_t_ns[0], done_ns + kPeriod_ns + 2 * kPeriod_ns);
  EXPECT_EQ(completed[1].done_t_ns, done_ns + kPeriod_ns + adc.scan_duration_ns());
}

TEST(SarAdc, IdleTimeIsSkipped) {
  SarAdc adc(default_params());
  auto input = [](unsigned, int64_t) { return 2.0; };
  scan_once(adc, 1'000, input);
  const uint64_t after_first = adc.clock_cycles();
  EXPECT_EQ(after_first, static_cast<uint64_t>(kCyclesPerScan + 1));

  std::vector<SarAdc::Scan> completed;
  adc.run_until(1'000'000'000, input, completed);  // one idle second
  adc.run_until(1'500'000'000, input, completed);
  EXPECT_TRUE(completed.empty());
  EXPECT_EQ(adc.clock_cycles(), after_first);  // not +1e6

  const auto scans = scan_once(adc, 2'000'000'000, input);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].done_t_ns, 2'000'000'000 + kCyclesPerScan * kPeriod_ns);
  EXPECT_EQ(scans[0].codes[0], SarAdc::ideal_code(2.0, kVref_v));
  EXPECT_EQ(adc.clock_cycles(), after_first + kCyclesPerScan + 1);
}

TEST(SarAdc, SameInputsTwiceGiveIdenticalResults) {
  auto run = [] {
    SarAdc adc(default_params());
    auto input = [](unsigned mux, int64_t t_ns) {
      return 2.5 + 2.4 * std::sin(2e-6 * static_cast<double>(t_ns) * (mux + 1));
    };
    std::vector<SarAdc::Scan> completed;
    // A 200 Hz timer with a few off-grid and colliding triggers thrown in.
    for (int64_t n = 0; n < 400; ++n) {
      const int64_t t_ns = n * 5'000'000 + (n % 3) * 333;
      adc.run_until(t_ns, input, completed);
      adc.trigger(t_ns);
      if (n % 50 == 7) {
        adc.run_until(t_ns + 40'000, input, completed);
        adc.trigger(t_ns + 40'000);
      }
    }
    adc.run_until(2'100'000'000, input, completed);
    return std::make_pair(completed, adc.clock_cycles());
  };
  const auto [first, first_cycles] = run();
  const auto [second, second_cycles] = run();
  ASSERT_EQ(first.size(), 400u);
  ASSERT_EQ(first.size(), second.size());
  EXPECT_EQ(first_cycles, second_cycles);
  for (size_t i = 0; i < first.size(); ++i) expect_same_scan(first[i], second[i]);
  EXPECT_TRUE(first[7].overrun);
  EXPECT_FALSE(first[8].overrun);
}

TEST(SarAdc, RejectsUnsupportedParameters) {
  SarAdc::Params params;
  params.channels = 0;
  EXPECT_THROW(SarAdc{params}, std::invalid_argument);
  params.channels = 8;
  EXPECT_THROW(SarAdc{params}, std::invalid_argument);
  params = SarAdc::Params{};
  params.clock_hz = 1.5e6 + 0.5;
  EXPECT_THROW(SarAdc{params}, std::invalid_argument);
  params = SarAdc::Params{};
  params.reference_v = 0.0;
  EXPECT_THROW(SarAdc{params}, std::invalid_argument);
}

TEST(SarAdc, NonIntegralPeriodClockStaysOnTheGrid) {
  SarAdc::Params params;
  params.clock_hz = 3.0e6;  // 333.33 ns: edges at floor(k * 1e9 / 3e6)
  SarAdc adc(params);
  EXPECT_EQ(adc.edge_time_ns(3), 1000);
  EXPECT_EQ(adc.edge_time_ns(4), 1333);
  EXPECT_EQ(adc.first_edge_at_or_after(1001), 4);
  EXPECT_EQ(adc.first_edge_at_or_after(1000), 3);
  auto input = [](unsigned, int64_t) { return 4.0; };
  const auto scans = scan_once(adc, 1001, input);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].done_t_ns, adc.edge_time_ns(4 + kCyclesPerScan));
  EXPECT_EQ(scans[0].codes[6], SarAdc::ideal_code(4.0, kVref_v));
}

TEST(SarAdc, ThroughputIsReported) {
  // Not a pass/fail bound (sanitizer builds are slow); recorded for the performance budget.
  SarAdc adc(default_params());
  auto input = [](unsigned mux, int64_t) { return 0.5 * mux; };
  std::vector<SarAdc::Scan> completed;
  completed.reserve(2000);
  const auto wall_start = std::chrono::steady_clock::now();
  for (int64_t n = 0; n < 2000; ++n) {
    const int64_t t_ns = n * 5'000'000;
    adc.run_until(t_ns, input, completed);
    adc.trigger(t_ns);
  }
  adc.run_until(10'000'000'000, input, completed);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  ASSERT_EQ(completed.size(), 2000u);
  const double cycles_per_s = static_cast<double>(adc.clock_cycles()) / wall_s;
  RecordProperty("clocked_cycles_per_wall_second", std::to_string(cycles_per_s));
  RecordProperty("virtual_to_wall_ratio", std::to_string(10.0 / wall_s));
  std::printf("SAR ADC: %.3g clocked cycles per wall second, %.0fx real time at 200 scans/s\n",
              cycles_per_s, 10.0 / wall_s);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The fault port (docs/adc.md, "Fault port").

// The SAR algorithm with register bits stuck: the trial the reference DAC sees and the decided code are
// the register's flip-flops, so a stuck bit is in both (it steers the search as well as the result).
int64_t sar_code_with_stuck_bits(double v, uint16_t stuck0, uint16_t stuck1) {
  int64_t code = 0;
  for (int b = 11; b >= 0; --b) {
    const int64_t trial = ((code | (int64_t{1} << b)) & ~int64_t{stuck0}) | stuck1;
    code = v >= static_cast<double>(trial) * kLsb_v ? trial : ((code & ~int64_t{stuck0}) | stuck1);
  }
  return code;
}

// Converts `volts` (seven per scan) on one ADC with `faults` driven from the start.
std::vector<SarAdc::Scan> convert_with_faults(const std::vector<double>& volts, const SarAdc::Faults& faults) {
  SarAdc adc(default_params());
  adc.set_faults(faults);
  size_t scan_index = 0;
  auto input = [&](unsigned mux, int64_t) { return volts.at(scan_index * 7 + mux); };
  std::vector<SarAdc::Scan> completed;
  for (scan_index = 0; scan_index < volts.size() / 7; ++scan_index) {
    const int64_t t_ns = static_cast<int64_t>(scan_index + 1) * 200'000;
    adc.run_until(t_ns, input, completed);
    adc.trigger(t_ns);
    adc.run_until(t_ns + 100'000, input, completed);
  }
  return completed;
}

std::vector<double> sweep_volts() {
  std::vector<double> volts;
  for (int k = 0; k < 4096; k += 3) volts.push_back((k + 0.5) * kLsb_v);
  while (volts.size() % 7 != 0) volts.push_back(kVref_v / 3);
  return volts;
}

TEST(SarAdcFaultPort, StuckBitsAreInEveryCodeAndSteerTheSearch) {
  const auto volts = sweep_volts();
  for (const auto& [stuck0, stuck1] : {std::pair<uint16_t, uint16_t>{0, 1u << 7}, {1u << 7, 0}, {1u << 11, 0},
                                       {0, 1u << 0}, {1u << 2, 1u << 9}}) {
    SarAdc::Faults faults;
    faults.stuck0_mask = stuck0;
    faults.stuck1_mask = stuck1;
    const auto scans = convert_with_faults(volts, faults);
    ASSERT_EQ(scans.size(), volts.size() / 7);
    size_t differs_from_ideal = 0;
    for (size_t n = 0; n < scans.size(); ++n) {
      for (unsigned mux = 0; mux < 7; ++mux) {
        const double v = volts[n * 7 + mux];
        const uint16_t code = scans[n].codes[mux];
        EXPECT_EQ(code & stuck1, stuck1) << "v=" << v;
        EXPECT_EQ(code & stuck0, 0) << "v=" << v;
        EXPECT_EQ(code, sar_code_with_stuck_bits(v, stuck0, stuck1)) << "v=" << v;
        if (code != SarAdc::ideal_code(v, kVref_v)) ++differs_from_ideal;
      }
    }
    EXPECT_GT(differs_from_ideal, volts.size() / 4) << "a stuck bit corrupts a good share of the codes";
  }
}

TEST(SarAdcFaultPort, InactivePortGivesTheFaultFreeConverter) {
  const auto volts = sweep_volts();
  const auto scans = convert_with_faults(volts, SarAdc::Faults{});
  for (size_t n = 0; n < scans.size(); ++n) {
    for (unsigned mux = 0; mux < 7; ++mux) {
      EXPECT_EQ(scans[n].codes[mux], SarAdc::ideal_code(volts[n * 7 + mux], kVref_v));
    }
  }
  SarAdc adc(default_params());
  EXPECT_EQ(adc.faults(), SarAdc::Faults{});
  EXPECT_THROW(adc.set_faults(SarAdc::Faults{.stuck0_mask = 0x1000}), std::invalid_argument);
  EXPECT_THROW(adc.set_faults(SarAdc::Faults{.reference_drop_v = kVref_v}), std::invalid_argument);
}

TEST(SarAdcFaultPort, NoEndOfConversionHoldsTheScanBusyAndTriggersOverrunIt) {
  auto input = [](unsigned mux, int64_t) { return 0.5 + 0.5 * mux; };
  SarAdc reference(default_params());
  const auto clean = scan_once(reference, 1'000'000, input);
  ASSERT_EQ(clean.size(), 1u);

  SarAdc adc(default_params());
  adc.set_faults(SarAdc::Faults{.no_end_of_conversion = true});
  std::vector<SarAdc::Scan> completed;
  adc.run_until(1'000'000, input, completed);
  adc.trigger(1'000'000);
  for (int64_t t = 2'000'000; t <= 10'000'000; t += 1'000'000) {
    adc.run_until(t, input, completed);
    adc.trigger(t);  // the timer keeps firing: every one finds the controller busy
  }
  adc.run_until(10'500'000, input, completed);
  EXPECT_TRUE(completed.empty());
  EXPECT_TRUE(adc.busy());
  // Released: the held conversion ends at the next edge, the scan goes on and reports the overrun.
  adc.set_faults(SarAdc::Faults{});
  adc.run_until(11'000'000, input, completed);
  ASSERT_EQ(completed.size(), 1u);
  EXPECT_TRUE(completed[0].overrun);
  EXPECT_EQ(completed[0].codes[0], clean[0].codes[0]);  // the held conversion kept its bits
  EXPECT_EQ(completed[0].codes, clean[0].codes);        // and the later channels are converted as ever
  EXPECT_FALSE(adc.busy());
}

TEST(SarAdcFaultPort, ComparatorOffsetAndReferenceDropMoveTheCodes) {
  const std::vector<double> volts = {1.0, 2.0, 2.5, 3.0, 4.0, 0.2, 4.4};
  const double offset_v = 10 * kLsb_v;
  const auto shifted = convert_with_faults(volts, SarAdc::Faults{.comparator_offset_v = offset_v});
  const auto dropped = convert_with_faults(volts, SarAdc::Faults{.reference_drop_v = 0.5});
  ASSERT_EQ(shifted.size(), 1u);
  ASSERT_EQ(dropped.size(), 1u);
  for (unsigned mux = 0; mux < 7; ++mux) {
    // It trips 10 LSB later: the same as converting v − 10 LSB.
    EXPECT_EQ(shifted[0].codes[mux], SarAdc::ideal_code(volts[mux] - offset_v, kVref_v));
    // Against a 4.5 V reference: floor(v / 4.5 · 4096), full scale from 4.5 V on.
    EXPECT_EQ(dropped[0].codes[mux], SarAdc::ideal_code(volts[mux] * kVref_v / 4.5, kVref_v));
  }
}
