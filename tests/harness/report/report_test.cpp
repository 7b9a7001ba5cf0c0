// The report library: the one CSV writer, the statistics, the JUnit writer and the plots.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "hil/report/csv.hpp"
#include "hil/report/file_io.hpp"
#include "hil/report/junit.hpp"
#include "hil/report/plot.hpp"
#include "hil/report/statistics.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hil::harness;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("hil-report-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

TEST(Csv, WritesShortestRoundTripNumbersAndEmptyFieldsForMissingValues) {
  const auto file = scratch("a.csv");
  {
    CsvWriter csv(file, {"name", "t_s", "count"});
    csv.add(std::string("x")).add(0.1).add(int64_t{-3});
    csv.end_row();
    csv.add(std::string("y")).add(std::numeric_limits<double>::quiet_NaN()).add(int64_t{0});
    csv.end_row();
    csv.close();
  }
  EXPECT_EQ(read_file(file), "name,t_s,count\nx,0.1,-3\ny,,0\n");
}

TEST(Csv, AFailedWriteNamesTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  CsvWriter csv("/dev/full", {"a"});
  for (int i = 0; i < 10; ++i) csv.add(1.0).end_row();
  try {
    csv.close();
    FAIL() << "a write to a full device was not reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

TEST(FileIo, AFailedWriteNamesTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  try {
    write_file("/dev/full", std::string(1 << 16, 'x'));
    FAIL() << "a write to a full device was not reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

TEST(Statistics, MeanAndSdOfKnownSets) {
  EXPECT_DOUBLE_EQ(mean_of({1, 2, 3, 4}), 2.5);
  EXPECT_NEAR(sample_sd_of({1, 2, 3, 4}), std::sqrt(5.0 / 3.0), 1e-15);
  EXPECT_DOUBLE_EQ(rms_of({3, -4}), std::sqrt(12.5));
  const Statistics s = statistics_of({0.5, 2.0, 1.0});
  EXPECT_EQ(s.n, 3u);
  EXPECT_DOUBLE_EQ(s.max, 2.0);
  EXPECT_NEAR(s.me, 3.5 / 3, 1e-15);
  EXPECT_EQ(statistics_of({}).n, 0u);
  EXPECT_EQ(sample_sd_of({7}), 0.0);
}

TEST(Statistics, AConstantRecordHasExactlyItsValueAndNoSpread) {
  const std::vector<double> constant(1001, 0.1);
  EXPECT_EQ(mean_of(constant), 0.1);
  EXPECT_EQ(sample_sd_of(constant), 0.0);
}

// Reference values: Wilson's formula evaluated independently (Newcombe 1998, table I, method 3: 81/263
// gives 0.2553 to 0.3662).
TEST(Statistics, WilsonIntervalsOfKnownCounts) {
  const Proportion p = wilson_interval(8, 10);
  EXPECT_DOUBLE_EQ(p.share, 0.8);
  EXPECT_NEAR(p.low, 0.4901624715366418, 1e-12);
  EXPECT_NEAR(p.high, 0.9433178485456248, 1e-12);
  const Proportion newcombe = wilson_interval(81, 263);
  EXPECT_NEAR(newcombe.low, 0.2553, 5e-5);
  EXPECT_NEAR(newcombe.high, 0.3662, 5e-5);
  // The ends: exactly 0 and 1, never outside [0, 1].
  EXPECT_EQ(wilson_interval(0, 10).low, 0.0);
  EXPECT_NEAR(wilson_interval(0, 10).high, 0.2775327998628892, 1e-12);
  EXPECT_EQ(wilson_interval(10, 10).high, 1.0);
  EXPECT_NEAR(wilson_interval(10, 10).low, 0.7224672001371107, 1e-12);
  const Proportion none = wilson_interval(0, 0);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_EQ(none.high, 1.0);
  // A wider confidence gives a wider interval.
  EXPECT_LT(wilson_interval(8, 10, 2.5758).low, p.low);
}

TEST(Junit, CountsFailuresAndEscapesText) {
  JunitSuite suite{"campaign <a>", {{"c.x", "ok", std::nullopt}, {"c.y", "bad & worse", "value = 3 > 2"}}};
  EXPECT_EQ(suite.failures(), 1u);
  EXPECT_EQ(junit_xml(suite),
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<testsuite name=\"campaign &lt;a&gt;\" tests=\"2\" failures=\"1\">\n"
            "  <testcase classname=\"c.x\" name=\"ok\"></testcase>\n"
            "  <testcase classname=\"c.y\" name=\"bad &amp; worse\"><failure message=\"value = 3 &gt; 2\"/></testcase>\n"
            "</testsuite>\n");
}

TEST(Plot, HistogramCountsEveryValueOnce) {
  std::vector<double> values;
  for (int i = 0; i < 100; ++i) values.push_back(std::sin(i) * 3);
  const PlotSeries h = histogram_series(values, "v", "#000");
  ASSERT_EQ(h.t_s.size(), h.value.size());
  double total = 0;
  for (size_t i = 0; i < h.value.size(); i += 2) total += h.value[i];  // each bin is drawn as two points
  EXPECT_EQ(total, 100.0);
  EXPECT_EQ(h.value.size(), 2u * 10);  // √100 bins
}

TEST(Plot, TimeSeriesAndLogAxesShareOneWriter) {
  const auto ts = scratch("ts.svg");
  write_svg_plot(ts, "a <title>", {{"p", {{"s", "#123456", {0, 1, 2}, {1, -1, 1}}}}});
  const std::string a = read_file(ts);
  EXPECT_NE(a.find("a &lt;title&gt;"), std::string::npos);
  EXPECT_NE(a.find("<polyline"), std::string::npos);
  const auto xy = scratch("xy.svg");
  XyPanel panel{"bode", "Hz", true, true, {{"gain", "#111111", {1, 10, 100, -1}, {10, 1, 0.1, 5}, false, false}}};
  write_xy_svg(xy, "xy", {panel});
  const std::string b = read_file(xy);
  EXPECT_NE(b.find(">100<"), std::string::npos) << "a decade tick on the log axis";
  EXPECT_EQ(b.find("nan"), std::string::npos) << "a point ≤ 0 on a log axis is left out";
}

}  // namespace
