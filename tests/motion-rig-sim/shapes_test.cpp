// Law shapes: still at both ends, exact derivatives against finite differences, closed-form peaks.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hil/rig/shapes.hpp"
#include "invalid_argument_message.hpp"

namespace {

using namespace hil::rig;
constexpr double kPi = std::numbers::pi;
const LawShape kShapes[] = {LawShape::one_minus_cos, LawShape::sine, LawShape::cycloidal, LawShape::minimum_jerk};

class ShapeTest : public ::testing::TestWithParam<LawShape> {};

TEST_P(ShapeTest, StartsAndEndsStillAtTheStartPose) {
  const LawShape shape = GetParam();
  const ShapeSample start = evaluate_law_shape(shape, 0.0);
  EXPECT_EQ(start.value, 0.0);
  EXPECT_EQ(start.d1, 0.0);
  const ShapeSample just_after = evaluate_law_shape(shape, 1e-9);
  EXPECT_NEAR(just_after.value, 0.0, 1e-12);
  EXPECT_NEAR(just_after.d1, 0.0, 1e-6);
  const ShapeSample just_before_end = evaluate_law_shape(shape, 1.0 - 1e-9);
  EXPECT_NEAR(just_before_end.value, 0.0, 1e-12);
  EXPECT_NEAR(just_before_end.d1, 0.0, 1e-6);
  const ShapeSample end = evaluate_law_shape(shape, 1.0);
  EXPECT_EQ(end.value, 0.0);
  EXPECT_EQ(end.d1, 0.0);
  // Only 1 − cos starts with a step in acceleration; the smoother shapes start at zero acceleration.
  if (shape != LawShape::one_minus_cos) EXPECT_NEAR(just_after.d2, 0.0, 1e-5);
}

TEST_P(ShapeTest, DerivativesMatchFiniteDifferences) {
  const LawShape shape = GetParam();
  const double h = 1e-6;
  const ShapePeaks peaks = law_shape_peaks(shape);
  for (int k = 1; k < 1000; ++k) {
    const double u = k / 1000.0 + 1.234e-4;  // off the half-period joint
    const ShapeSample s = evaluate_law_shape(shape, u);
    const ShapeSample lo = evaluate_law_shape(shape, u - h), hi = evaluate_law_shape(shape, u + h);
    EXPECT_NEAR(s.d1, (hi.value - lo.value) / (2 * h), 1e-7 * peaks.d1) << "u = " << u;
    EXPECT_NEAR(s.d2, (hi.d1 - lo.d1) / (2 * h), 1e-6 * peaks.d2) << "u = " << u;
  }
}

TEST_P(ShapeTest, PeaksMatchTheClosedForms) {
  const LawShape shape = GetParam();
  double value = 0, d1 = 0, d2 = 0;
  for (int k = 0; k <= 200000; ++k) {
    const ShapeSample s = evaluate_law_shape(shape, k / 200000.0);
    value = std::max(value, std::abs(s.value));
    d1 = std::max(d1, std::abs(s.d1));
    d2 = std::max(d2, std::abs(s.d2));
  }
  const ShapePeaks peaks = law_shape_peaks(shape);
  EXPECT_NEAR(value, peaks.value, 1e-8);
  EXPECT_NEAR(d1, peaks.d1, 1e-7 * peaks.d1);
  EXPECT_NEAR(d2, peaks.d2, 1e-7 * peaks.d2);
}

TEST_P(ShapeTest, RestToRestShapesReachOneAtHalfPeriod) {
  const LawShape shape = GetParam();
  const ShapeSample mid = evaluate_law_shape(shape, 0.5);
  if (shape == LawShape::sine) {
    // The full-wave sine: +1 at a third, -1 at two thirds, through zero at the half period.
    EXPECT_NEAR(evaluate_law_shape(shape, 1.0 / 3.0).value, 1.0, 1e-12);
    EXPECT_NEAR(evaluate_law_shape(shape, 2.0 / 3.0).value, -1.0, 1e-12);
    EXPECT_NEAR(mid.value, 0.0, 1e-12);
  } else {
    EXPECT_NEAR(mid.value, 1.0, 1e-12);
    EXPECT_NEAR(mid.d1, 0.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(AllShapes, ShapeTest, ::testing::ValuesIn(kShapes),
                         [](const auto& info) { return std::string(law_shape_name(info.param)); });

TEST(PeriodicShape, BenchLawPeaksAsAnalytic) {
  // 60 deg at 1 Hz, 1 − cos: peak rate π·A·f = 188.5 deg/s, peak acceleration 2π²·A·f².
  const double a_deg = 60.0, f = 1.0;
  const PeriodicShape law{LawShape::one_minus_cos, f, 1, 0.0};
  double rate = 0, accel = 0;
  for (int k = 0; k <= 100000; ++k) {
    const ShapeSample s = law.at(k * 1e-5);
    rate = std::max(rate, std::abs(a_deg * s.d1));
    accel = std::max(accel, std::abs(a_deg * s.d2));
  }
  EXPECT_NEAR(rate, kPi * a_deg * f, 1e-6);
  EXPECT_NEAR(accel, 2 * kPi * kPi * a_deg * f * f, 1e-6);
  EXPECT_NEAR(rate, 188.4956, 1e-4);
}

TEST(PeriodicShape, OnePeriodThenStillOrRepeated) {
  const PeriodicShape once{LawShape::minimum_jerk, 0.5, 1, 1.0};
  EXPECT_DOUBLE_EQ(once.end_time_s(), 3.0);
  for (const double t : {0.0, 0.99, 3.0, 3.5, 10.0}) {
    const ShapeSample s = once.at(t);
    EXPECT_EQ(s.value, 0.0) << t;
    EXPECT_EQ(s.d1, 0.0) << t;
    EXPECT_EQ(s.d2, 0.0) << t;
  }
  EXPECT_NEAR(once.at(2.0).value, 1.0, 1e-12);
  // Time derivatives carry the frequency.
  const ShapeSample u = evaluate_law_shape(LawShape::minimum_jerk, 0.3);
  const ShapeSample t = once.at(1.6);
  EXPECT_NEAR(t.d1, 0.5 * u.d1, 1e-12);
  EXPECT_NEAR(t.d2, 0.25 * u.d2, 1e-12);

  const PeriodicShape forever{LawShape::cycloidal, 2.0, 0, 0.0};
  EXPECT_TRUE(std::isinf(forever.end_time_s()));
  EXPECT_NEAR(forever.at(100.25).value, forever.at(0.25).value, 1e-9);
  const PeriodicShape three{LawShape::cycloidal, 2.0, 3, 0.0};
  EXPECT_NEAR(three.at(1.25).value, 1.0, 1e-12);
  EXPECT_EQ(three.at(1.75).value, 0.0);
}

TEST(PeriodicShape, BadParametersAreRejectedNamingTheField) {
  const auto message = hil::rig::test::invalid_argument_message;
  PeriodicShape p{LawShape::sine, -1.0, 1, 0.0};
  EXPECT_NE(message([&] { p.validate("rotation"); }).find("rotation.frequency_hz"), std::string::npos);
  p = {LawShape::sine, 1.0, 1, -2.0};
  EXPECT_NE(message([&] { p.validate(); }).find("law.start_time_s"), std::string::npos);
  EXPECT_NE(message([] { law_shape_from_name("square", "motion.shape"); }).find("motion.shape"), std::string::npos);
  EXPECT_EQ(law_shape_from_name("minimum_jerk"), LawShape::minimum_jerk);
}

TEST(MinimumJerkRise, IntegralMatchesAndEndsFlat) {
  double sum = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) sum += minimum_jerk_rise((k + 0.5) / n).value / n;
  EXPECT_NEAR(sum, 0.5, 1e-9);
  EXPECT_NEAR(minimum_jerk_rise_integral(1.0), 0.5, 1e-15);
  EXPECT_NEAR(minimum_jerk_rise_integral(0.3), 2.5 * std::pow(0.3, 4) - 3 * std::pow(0.3, 5) + std::pow(0.3, 6), 1e-15);
  EXPECT_EQ(minimum_jerk_rise(1.0).d1, 0.0);
  EXPECT_EQ(minimum_jerk_rise(1.0).d2, 0.0);
}

}  // namespace
