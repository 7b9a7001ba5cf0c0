// The report library's tools for long runs: the plot decimator that keeps a series' spikes within a
// bounded number of points, and the scratch file that keeps a stream out of memory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "hil/report/plot.hpp"
#include "hil/report/spill_file.hpp"

namespace {

using hil::harness::SeriesDecimator;
using hil::harness::SpillFile;

TEST(SeriesDecimator, AShortSeriesIsKeptWhole) {
  SeriesDecimator d(10);
  for (int i = 0; i < 40; ++i) d.add(i * 0.1, std::sin(i));
  const auto s = d.series("x", "#000");
  ASSERT_EQ(s.t_s.size(), 40u);
  EXPECT_DOUBLE_EQ(s.value[7], std::sin(7));
}

TEST(SeriesDecimator, ALongSeriesIsBoundedAndKeepsItsSpikesAndEnds) {
  SeriesDecimator d(1000);
  const size_t n = 3'600'000;  // an hour at 1 kHz
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    const double v = i == 1'234'567 ? 50.0 : i == 2'999'999 ? -70.0 : std::sin(t);
    d.add(t, v);
  }
  EXPECT_EQ(d.points_seen(), n);
  const auto s = d.series("x", "#000");
  EXPECT_LE(s.t_s.size(), 4002u);
  EXPECT_GE(s.t_s.size(), 1000u);
  EXPECT_TRUE(std::is_sorted(s.t_s.begin(), s.t_s.end()));
  EXPECT_DOUBLE_EQ(s.t_s.front(), 0.0);
  EXPECT_DOUBLE_EQ(s.t_s.back(), static_cast<double>(n - 1) * 1e-3);
  EXPECT_DOUBLE_EQ(*std::max_element(s.value.begin(), s.value.end()), 50.0);
  EXPECT_DOUBLE_EQ(*std::min_element(s.value.begin(), s.value.end()), -70.0);
  const auto spike = std::find(s.value.begin(), s.value.end(), 50.0) - s.value.begin();
  EXPECT_DOUBLE_EQ(s.t_s[static_cast<size_t>(spike)], 1234.567);
}

TEST(SpillFile, RecordsComeBackBitForBitAndTheSearchIsUpperBound) {
  SpillFile f(3);
  std::vector<double> times;
  for (int i = 0; i < 20'000; ++i) {
    const double t = (i / 2) * 0.5;  // every time twice: the search must find the first after both
    times.push_back(t);
    const double r[3] = {t, std::sqrt(static_cast<double>(i)), -1.0 / (i + 1)};
    f.append(r);
  }
  ASSERT_EQ(f.size(), 20'000u);
  for (int i : {0, 1, 4095, 4096, 4097, 12'345, 19'999}) {
    EXPECT_EQ(f.at(static_cast<size_t>(i))[1], std::sqrt(static_cast<double>(i)));
    EXPECT_EQ(f.at(static_cast<size_t>(i))[2], -1.0 / (i + 1));
  }
  for (double q : {-1.0, 0.0, 0.25, 17.5, 2499.5, 4999.5, 6000.0}) {
    const size_t expected = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), q) - times.begin());
    for (size_t hint : {size_t{0}, size_t{5}, size_t{9999}, size_t{19'999}, size_t{20'000}}) {
      EXPECT_EQ(f.upper_bound(q, 0, hint), expected) << "value " << q << " hint " << hint;
    }
  }
  // Appending after reading: the new records are found too.
  const double r[3] = {7000.0, 1, 2};
  f.append(r);
  EXPECT_EQ(f.upper_bound(6000.0, 0, 0), 20'000u);
  EXPECT_EQ(f.at(20'000)[0], 7000.0);
}

TEST(SpillFile, LeavesNoFileBehind) {
  const auto dir = std::filesystem::temp_directory_path() / ("spill-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    SpillFile f(2, dir);
    const double r[2] = {1, 2};
    f.append(r);
    EXPECT_TRUE(std::filesystem::is_empty(dir));  // unlinked at once
    EXPECT_EQ(f.at(0)[1], 2.0);
  }
  std::filesystem::remove_all(dir);
  EXPECT_THROW(SpillFile(2, dir / "missing"), std::runtime_error);
}

}  // namespace
