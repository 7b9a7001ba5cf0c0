#include "hil/reconstruction/sample_interpolation.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace hil::reconstruction {
namespace {

std::vector<double> grid(int n, double h, double jitter = 0) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = i * h + (i % 2 ? jitter : 0.0);
  return t;
}

TEST(SampleInterpolation, CubicSplineIsExactForCubics) {
  // Not-a-knot reproduces any cubic exactly, even on an uneven grid.
  const auto t = grid(12, 0.1, 0.013);
  auto f = [](double x) { return Eigen::Vector3d(1 + 2 * x - 3 * x * x + 0.5 * x * x * x, x * x, -x); };
  std::vector<Eigen::Vector3d> y;
  for (double x : t) y.push_back(f(x));
  const SampleInterpolant s(t, y, Interpolation::cubic_spline);
  for (double x = 0; x <= t.back(); x += 0.0137) EXPECT_LT((s.at(x) - f(x)).norm(), 1e-12) << x;
}

TEST(SampleInterpolation, LinearAndHold) {
  const SampleInterpolant linear({0, 1, 2}, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 4, 6), Eigen::Vector3d(2, 4, 6)},
                                 Interpolation::linear);
  EXPECT_LT((linear.at(0.25) - Eigen::Vector3d(0.5, 1, 1.5)).norm(), 1e-15);
  const SampleInterpolant hold({0, 1, 2}, {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 4, 6), Eigen::Vector3d(1, 1, 1)},
                               Interpolation::zero_order_hold);
  EXPECT_EQ(hold.at(0.99), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(hold.at(1.5), Eigen::Vector3d(2, 4, 6));
  // Ends are held, not extrapolated.
  EXPECT_EQ(linear.at(-1), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(linear.at(5), Eigen::Vector3d(2, 4, 6));
}

// Error on a 1-Hz sine sampled at 200 Hz: linear ~h²/8·ω², spline ~(5/384)·h⁴·ω⁴ (interior).
TEST(SampleInterpolation, SplineErrorIsFourthOrder) {
  const double w = 2 * std::numbers::pi;
  auto max_error = [&](double h, Interpolation kind) {
    const int n = static_cast<int>(4.0 / h) + 1;
    const auto t = grid(n, h);
    std::vector<Eigen::Vector3d> y;
    for (double x : t) y.emplace_back(std::sin(w * x), 0, 0);
    const SampleInterpolant s(t, y, kind);
    double worst = 0;
    for (double x = 0.5; x < 3.5; x += h / 7) worst = std::max(worst, std::abs(s.at(x).x() - std::sin(w * x)));
    return worst;
  };
  const double h = 1.0 / 200;
  const double linear = max_error(h, Interpolation::linear);
  const double spline = max_error(h, Interpolation::cubic_spline);
  EXPECT_NEAR(linear, h * h / 8 * w * w, 0.05 * h * h / 8 * w * w);
  EXPECT_LT(spline, 1.2 * 5.0 / 384 * std::pow(h * w, 4));
  // Halving h divides the spline's error by ~16.
  const double ratio = max_error(2 * h, Interpolation::cubic_spline) / spline;
  EXPECT_GT(ratio, 14);
  EXPECT_LT(ratio, 18);
}

TEST(SampleInterpolation, RejectsBadInput) {
  EXPECT_THROW(SampleInterpolant({}, {}, Interpolation::linear), std::invalid_argument);
  EXPECT_THROW(SampleInterpolant({0, 0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, Interpolation::linear),
               std::invalid_argument);
  EXPECT_THROW(SampleInterpolant({0, 1}, {Eigen::Vector3d::Zero()}, Interpolation::linear), std::invalid_argument);
  EXPECT_THROW(SampleInterpolant({0, 1}, {Eigen::Vector3d::Zero(), Eigen::Vector3d(NAN, 0, 0)}, Interpolation::linear),
               std::invalid_argument);
}

}  // namespace
}  // namespace hil::reconstruction
