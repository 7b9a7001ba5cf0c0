// The device's random numbers: reference vectors, pinned outputs, statistics, stream separation.
#include "hil/device/rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace hil::device {
namespace {

// Test properties keep their digits (std::to_string would print small errors as 0.000000).
std::string sci(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6e", value);
  return text;
}

// Vigna's published splitmix64 sequence for the seed 1234567.
TEST(SplitMix64, MatchesReferenceVector) {
  SplitMix64 sm(1234567);
  const std::uint64_t expected[] = {6457827717110365317ULL, 3203168211198807973ULL, 9817491932198370423ULL,
                                    4593380528125082431ULL, 16408922859458223821ULL};
  for (std::uint64_t e : expected) EXPECT_EQ(sm.next(), e);
}

// The xoshiro256** reference C code from the state {1, 2, 3, 4}.
TEST(Rng, Xoshiro256StarStarMatchesReferenceVector) {
  Rng rng = Rng::from_state({1, 2, 3, 4});
  const std::uint64_t expected[] = {11520ULL,
                                    0ULL,
                                    1509978240ULL,
                                    1215971899390074240ULL,
                                    1216172134540287360ULL,
                                    607988272756665600ULL,
                                    16172922978634559625ULL,
                                    8476171486693032832ULL,
                                    10595114339597558777ULL,
                                    2904607092377533576ULL};
  for (std::uint64_t e : expected) EXPECT_EQ(rng.next(), e);
}

TEST(Rng, AllZeroStateIsRejected) { EXPECT_THROW(Rng::from_state({0, 0, 0, 0}), std::invalid_argument); }

// Pinned once from the specification in rng.hpp (and an independent re-implementation); any change
// here changes every seeded run of the device.
TEST(Rng, ForStreamFirstOutputsArePinned) {
  Rng a = Rng::for_stream(42, 0);
  EXPECT_EQ(a.next(), 0x99d74bc9d11b61dcULL);
  EXPECT_EQ(a.next(), 0xa23c920758bab687ULL);
  EXPECT_EQ(a.next(), 0xd46ea1099f49bfe9ULL);
  EXPECT_EQ(a.next(), 0x00b8eb01be75314cULL);
  Rng b = Rng::for_stream(42, 1);
  EXPECT_EQ(b.next(), 0x569557c4e31ab813ULL);
  EXPECT_EQ(b.next(), 0xefd19cf45488a592ULL);
  Rng c = Rng::for_stream(0, 0);
  EXPECT_EQ(c.next(), 0x82a2a37b4328d859ULL);
  EXPECT_EQ(c.next(), 0x1e4b91991f027b82ULL);
}

TEST(Rng, UniformIsTheTop53BitsAndPinned) {
  Rng a = Rng::for_stream(42, 0);
  EXPECT_EQ(a.uniform(), 0x1.33ae9793a236cp-1);
  EXPECT_EQ(a.uniform(), 0x1.4479240eb1756p-1);
  EXPECT_EQ(a.uniform(), 0x1.a8dd42133e937p-1);
  EXPECT_EQ(a.uniform(), 0x1.71d6037cea600p-9);

  Rng b = Rng::for_stream(7, 3);
  Rng c = b;
  for (int i = 0; i < 1000; ++i) {
    const double u = b.uniform();
    EXPECT_EQ(u, static_cast<double>(c.next() >> 11) * 0x1.0p-53);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(Rng, NormalFirstOutputsArePinned) {
  Rng rng = Rng::for_stream(42, 7);
  const double expected[] = {0x1.8349899dd5c60p-2,  -0x1.3784cd7db6c3ep-5, 0x1.a0b0d34eda275p-2,
                             -0x1.62812f747aafbp-2, 0x1.7fc526b377fa7p-1,  -0x1.33fa400128b02p-1,
                             -0x1.ae36d93928ddap-1, 0x1.72bdea0c472e3p+0};
  for (double e : expected) EXPECT_EQ(rng.normal(), e);
}

// 200 000 draws go through the wedge (~2900 times) and the tail (~50 times) as well: a hash of their
// bit patterns and the final state, pinned from an independent re-implementation.
TEST(Rng, NormalLongSequenceHashIsPinned) {
  Rng rng = Rng::for_stream(2024, 3);
  std::uint64_t hash = 0;
  for (int i = 0; i < 200'000; ++i) hash = hash * 31 + std::bit_cast<std::uint64_t>(rng.normal());
  EXPECT_EQ(hash, 0x39f95c23b0661e0cULL);
  const Rng::State expected_state = {0xa0b84a463d38d92fULL, 0xcb3e1f0b982ef67cULL, 0x26e96fc14c04cdb3ULL,
                                     0x8fa901e70763968aULL};
  EXPECT_EQ(rng.state(), expected_state);
}

double standard_normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// Moments and shape against bounds of about 5 standard errors (deterministic for the fixed seed).
TEST(Rng, NormalHasUnitGaussianStatistics) {
  constexpr int kDraws = 4'000'000;
  Rng rng = Rng::for_stream(12345, 0);
  std::vector<double> z(kDraws);
  double sum = 0.0;
  double sum_sq = 0.0;
  double sum_cube = 0.0;
  double sum_fourth = 0.0;
  int beyond_r = 0;
  int beyond_3 = 0;
  for (double& v : z) {
    v = rng.normal();
    const double sq = v * v;
    sum += v;
    sum_sq += sq;
    sum_cube += sq * v;
    sum_fourth += sq * sq;
    if (std::abs(v) > 3.654152885361009) ++beyond_r;
    if (std::abs(v) > 3.0) ++beyond_3;
  }
  const double n = kDraws;
  const double mean = sum / n;
  const double variance = sum_sq / n - mean * mean;
  EXPECT_LT(std::abs(mean), 5.0 / std::sqrt(n));
  EXPECT_LT(std::abs(variance - 1.0), 5.0 * std::sqrt(2.0 / n));
  EXPECT_LT(std::abs(sum_cube / n), 5.0 * std::sqrt(15.0 / n));
  EXPECT_LT(std::abs(sum_fourth / n - 3.0), 5.0 * std::sqrt(96.0 / n));

  // The tail beyond the ziggurat's base strip, and beyond 3 sigma.
  const double p_r = std::erfc(3.654152885361009 / std::numbers::sqrt2);
  EXPECT_LT(std::abs(beyond_r - n * p_r), 5.0 * std::sqrt(n * p_r));
  const double p_3 = std::erfc(3.0 / std::numbers::sqrt2);
  EXPECT_LT(std::abs(beyond_3 - n * p_3), 5.0 * std::sqrt(n * p_3));

  // Kolmogorov-Smirnov distance to the normal CDF; 1.95/sqrt(n) is the 0.1 % critical value.
  std::sort(z.begin(), z.end());
  double ks = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const double cdf = standard_normal_cdf(z[i]);
    ks = std::max({ks, std::abs(cdf - i / n), std::abs((i + 1) / n - cdf)});
  }
  EXPECT_LT(ks, 1.95 / std::sqrt(n));
  RecordProperty("ks_distance", sci(ks));
}

TEST(Rng, StreamsAndSeedsAreIndependent) {
  constexpr int kDraws = 200'000;
  const auto correlation = [&](Rng a, Rng b) {
    double sum_ab = 0.0;
    for (int i = 0; i < kDraws; ++i) sum_ab += a.normal() * b.normal();
    return sum_ab / kDraws;
  };
  const double bound = 5.0 / std::sqrt(static_cast<double>(kDraws));
  EXPECT_LT(std::abs(correlation(Rng::for_stream(1, 0), Rng::for_stream(1, 1))), bound);
  EXPECT_LT(std::abs(correlation(Rng::for_stream(1, 0), Rng::for_stream(2, 0))), bound);
  EXPECT_LT(std::abs(correlation(Rng::for_stream(1, 5), Rng::for_stream(5, 1))), bound);

  // Small seeds and streams must not map onto each other's states.
  std::vector<Rng::State> states;
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    for (std::uint64_t stream = 0; stream < 16; ++stream) states.push_back(Rng::for_stream(seed, stream).state());
  }
  std::sort(states.begin(), states.end());
  EXPECT_EQ(std::adjacent_find(states.begin(), states.end()), states.end());
}

TEST(Rng, CopiesReplayTheSameSequence) {
  Rng a = Rng::for_stream(99, 4);
  for (int i = 0; i < 10; ++i) a.normal();
  Rng b = a;
  for (int i = 0; i < 10'000; ++i) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(a.normal()), std::bit_cast<std::uint64_t>(b.normal()));
  }
}

double ulps_apart(double a, double b) {
  if (a == b) return 0.0;
  return std::abs(a - b) / (std::nextafter(std::abs(b), std::numeric_limits<double>::infinity()) - std::abs(b));
}

TEST(PortableMath, ExpAgreesWithTheCLibraryWithinFewUlps) {
  double worst = 0.0;
  Rng rng = Rng::for_stream(5, 5);
  for (int i = 0; i < 200'000; ++i) {
    const double x = -745.0 + 1454.0 * rng.uniform();
    worst = std::max(worst, ulps_apart(portable_exp(x), std::exp(x)));
  }
  for (int i = 0; i < 200'000; ++i) {
    const double x = -8.0 * rng.uniform();  // the ziggurat's range
    worst = std::max(worst, ulps_apart(portable_exp(x), std::exp(x)));
  }
  EXPECT_LE(worst, 4.0);
  RecordProperty("exp_worst_ulps", sci(worst));
  EXPECT_EQ(portable_exp(0.0), 1.0);
  EXPECT_EQ(portable_exp(-1000.0), 0.0);
  EXPECT_TRUE(std::isinf(portable_exp(1000.0)));
  EXPECT_TRUE(std::isnan(portable_exp(std::numeric_limits<double>::quiet_NaN())));
}

TEST(PortableMath, LogAgreesWithTheCLibraryWithinFewUlps) {
  double worst = 0.0;
  Rng rng = Rng::for_stream(6, 6);
  for (int i = 0; i < 200'000; ++i) {
    const double x = 1.0 - rng.uniform();  // (0, 1]: the ziggurat's range
    worst = std::max(worst, ulps_apart(portable_log(x), std::log(x)));
  }
  for (int i = 0; i < 200'000; ++i) {
    const double x = std::ldexp(1.0 + rng.uniform(), static_cast<int>(rng.next() % 2000) - 1000);
    worst = std::max(worst, ulps_apart(portable_log(x), std::log(x)));
  }
  EXPECT_LE(worst, 4.0);
  RecordProperty("log_worst_ulps", sci(worst));
  EXPECT_EQ(portable_log(1.0), 0.0);
  EXPECT_NEAR(portable_log(std::numeric_limits<double>::denorm_min()), std::log(std::numeric_limits<double>::denorm_min()),
              1e-12);
  EXPECT_TRUE(std::isinf(portable_log(0.0)));
  EXPECT_TRUE(std::isnan(portable_log(-1.0)));
}

}  // namespace
}  // namespace hil::device
