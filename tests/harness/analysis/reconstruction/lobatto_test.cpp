#include "hil/reconstruction/lobatto.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace hil::reconstruction {
namespace {

using Vector1 = Eigen::Matrix<double, 1, 1>;

TEST(Lobatto, KronrodRuleIsExactToDegreeNine) {
  // With a tolerance that accepts the first pass, the 7-point Kronrod value is returned: exact to degree 9.
  LobattoOptions loose;
  loose.absolute_tolerance = 1e6;
  LobattoStats stats;
  auto f = [](double x) { return Vector1(std::pow(x, 9) - 3 * std::pow(x, 4) + 1); };
  const double exact = 1024.0 / 10 - 3 * 32.0 / 5 + 2;
  EXPECT_NEAR(integrate_lobatto<Vector1>(f, 0.0, 2.0, loose, &stats)(0), exact, 1e-12);
  EXPECT_EQ(stats.intervals, 1);
  EXPECT_EQ(stats.evaluations, 7);
  // At the default tolerance the value is the same to 1e-9.
  EXPECT_NEAR(integrate_lobatto<Vector1>(f, 0.0, 2.0)(0), exact, 1e-9);
}

TEST(Lobatto, MeetsTheAbsoluteTolerance) {
  for (double tol : {1e-6, 1e-9, 1e-12}) {
    LobattoOptions options;
    options.absolute_tolerance = tol;
    const Eigen::Vector2d value = integrate_lobatto<Eigen::Vector2d>(
        [](double x) { return Eigen::Vector2d(std::sin(x), std::exp(-x * x)); }, 0.0, 10.0, options);
    EXPECT_NEAR(value(0), 1 - std::cos(10.0), tol);
    EXPECT_NEAR(value(1), std::sqrt(std::numbers::pi) / 2 * std::erf(10.0), tol);
  }
}

// At abscissae of hours (s ≈ 8600, past two wraps of a 32-bit µs clock) a tolerance below the integrand's
// rounding floor (|f′|·ε·|s| per unit length) cannot be met by any split: the rule stops at the floor
// with bounded work instead of splitting to the floating-point resolution of s, and the value is right
// to that floor.
TEST(Lobatto, StopsAtTheRoundingFloorOfLargeAbscissae) {
  LobattoOptions options;
  options.absolute_tolerance = 1e-22;
  LobattoStats stats;
  const double a = 8600.0, b = 8600.005;
  const auto f = [](double x) { return Vector1(std::sin(x)); };
  const double value = integrate_lobatto<Vector1>(f, a, b, options, &stats)(0);
  EXPECT_LT(stats.evaluations, 2000);
  EXPECT_NEAR(value, std::cos(a) - std::cos(b), 1e-14);
}

TEST(Lobatto, EmptyIntervalAndBadIntegrand) {
  EXPECT_EQ(integrate_lobatto<Vector1>([](double) { return Vector1(1); }, 1.0, 1.0)(0), 0.0);
  EXPECT_THROW(integrate_lobatto<Vector1>([](double x) { return Vector1(1 / (x - 0.5)); }, 0.0, 1.0),
               std::runtime_error);
}

}  // namespace
}  // namespace hil::reconstruction
