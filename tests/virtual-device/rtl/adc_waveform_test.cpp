// The traced copy of the SAR ADC (AdcWaveform) as an observer of SarAdc: it changes no code, it writes
// a file only inside its window's run, and it refuses what it cannot do.
#include "hil/device/adc_waveform.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using hil::device::AdcWaveform;
using hil::device::SarAdc;

// A file in this process's scratch folder, removed when the process ends.
std::filesystem::path scratch_file(const std::string& name) {
  struct Scratch {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hil-adc-waveform-" + std::to_string(::getpid()));
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  };
  static const Scratch scratch;
  std::filesystem::create_directories(scratch.dir);
  return scratch.dir / name;
}

// 40 scans of slowly moving inputs every 50 us (overruns included: a scan takes 98 us).
std::vector<SarAdc::Scan> scans_of(SarAdc& adc) {
  const auto input = [](unsigned mux, int64_t t_ns) { return 2.5 + 2.0 * std::sin(1e-6 * static_cast<double>(t_ns) + mux); };
  std::vector<SarAdc::Scan> completed;
  for (int64_t t = 10'000; t < 2'000'000; t += 50'000) {
    adc.run_until(t, input, completed);
    adc.trigger(t);
  }
  adc.run_until(3'000'000, input, completed);
  return completed;
}

TEST(AdcWaveform, AnObservedAdcConvertsTheSameCodes) {
  SarAdc plain(SarAdc::Params{});
  const auto expected = scans_of(plain);
  ASSERT_GT(expected.size(), 10u);

  const auto file = scratch_file("same.fst");
  AdcWaveform waveform(file, 500'000, 1'500'000);
  SarAdc::Params params;
  params.observer = &waveform;
  SarAdc traced(params);
  const auto got = scans_of(traced);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].codes, expected[i].codes) << "scan " << i;
    EXPECT_EQ(got[i].done_t_ns, expected[i].done_t_ns) << "scan " << i;
    EXPECT_EQ(got[i].overrun, expected[i].overrun) << "scan " << i;
  }
  waveform.close();
  EXPECT_GT(std::filesystem::file_size(file), 0u);
  // Two dumps per clock while converting and nothing outside the window: at most two per clock period of it.
  EXPECT_GT(waveform.dumps(), 1000u);
  EXPECT_LE(waveform.dumps(), 2u * 1000u + 1u);
  waveform.close();  // a second close does nothing
}

TEST(AdcWaveform, AnalogPointsBetweenEvaluationsAreDumpedAtTheirTimes) {
  const auto file = scratch_file("analog.fst");
  AdcWaveform waveform(file, 0, 1'000'000);
  // Chain by chain, as the device node gives them; the times interleave with nothing else.
  for (unsigned mux = 0; mux < SarAdc::kMuxInputs; ++mux) {
    for (int64_t t = 100'000; t <= 500'000; t += 100'000) waveform.analog_point(mux, t, {1.0 + mux, 2.0, 3.0 + t * 1e-9});
  }
  waveform.advance_to(1'000'000);
  waveform.close();
  EXPECT_EQ(waveform.dumps(), 5u) << "one dump per grid time, whatever the number of chains";
}

TEST(AdcWaveform, RefusesABadWindowAndAFileItCannotWrite) {
  EXPECT_THROW(AdcWaveform(scratch_file("w.fst"), 10, 10), std::invalid_argument);
  EXPECT_THROW(AdcWaveform(scratch_file("w.fst"), -1, 10), std::invalid_argument);
  try {
    AdcWaveform(scratch_file("no-such-folder") / "x.fst", 0, 10);
    FAIL() << "no error for a folder that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.fst"), std::string::npos) << e.what();
  }
}

TEST(AdcWaveform, SignalTableNamesEachSignalOnce) {
  std::set<std::string> names;
  for (const auto& s : hil::device::waveform_signals()) {
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
    EXPECT_EQ(s.bits == 0, s.unit == "V") << s.name << ": the real signals are the voltages";
  }
  EXPECT_EQ(names.size(), 41u);
}

}  // namespace
