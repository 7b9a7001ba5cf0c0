// Adaptive Gauss-Lobatto quadrature with a Kronrod extension (Gander & Gautschi, "Adaptive quadrature
// - revisited", BIT 40, 2000): the method of Matlab's quadl, which the paper used at an absolute tolerance
// of 1e-9 for the double integration of the acceleration (section II.A).
//
// On each interval the 4-point Gauss-Lobatto rule and its 7-point Kronrod extension are compared; where
// they differ by more than the interval's share of the tolerance the interval is split at the seven
// nodes (which reuses every evaluation). Vector-valued: the worst component decides.
//
// As in Gander and Gautschi's own termination test, an interval is also accepted when the two rules agree
// to what the integrand can be resolved at its abscissae: a node s is a double, rounded by up to
// ε·|s|/2, so f(s) carries an error of about |f′|·ε·|s|, and the rules' difference one of
// kResolutionFactor·ε·max(|a|,|b|)·(spread of f over the nodes) (|f′|·(b − a) ≈ the spread). Without it a
// tolerance below that floor (a long record's share, at instants of hours) split every interval down
// to the floating-point resolution of the time axis: exponential work.
#pragma once

#include <cmath>
#include <algorithm>
#include <cstddef>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

namespace hil::reconstruction {

// The rounding floor's safety factor over the estimate |f′|·ε·|s| (see above).
inline constexpr double kResolutionFactor = 4.0;

struct LobattoOptions {
  double absolute_tolerance = 1e-9;  // paper II.A: quadl at 1e-9
  int max_depth = 30;                // a split below this depth is refused (an integrand that never converges)
};

struct LobattoStats {
  long evaluations = 0;
  long intervals = 0;
};

// ∫_a^b f(s) ds for f returning a fixed-size Eigen vector. Throws std::runtime_error if the tolerance
// cannot be met within max_depth (a discontinuous or non-finite integrand).
template <typename Vector, typename F>
Vector integrate_lobatto(F&& f, double a, double b, const LobattoOptions& options = {}, LobattoStats* stats = nullptr) {
  static const double alpha = std::sqrt(2.0 / 3.0);
  static const double beta = 1.0 / std::sqrt(5.0);
  LobattoStats local;
  LobattoStats& s = stats ? *stats : local;
  if (!(b > a)) return Vector::Zero();
  const double length = b - a;

  // Recursion over [lo, hi] with the end values known; the tolerance is shared in proportion to length.
  auto step = [&](auto&& self, double lo, double hi, const Vector& f_lo, const Vector& f_hi, int depth) -> Vector {
    const double h = 0.5 * (hi - lo);
    const double m = 0.5 * (lo + hi);
    const double x[5] = {m - alpha * h, m - beta * h, m, m + beta * h, m + alpha * h};
    Vector fx[5];
    for (int i = 0; i < 5; ++i) fx[i] = f(x[i]);
    s.evaluations += 5;
    const Vector lobatto4 = (h / 6.0) * (f_lo + f_hi + 5.0 * (fx[1] + fx[3]));
    const Vector kronrod7 =
        (h / 1470.0) * (77.0 * (f_lo + f_hi) + 432.0 * (fx[0] + fx[4]) + 625.0 * (fx[1] + fx[3]) + 672.0 * fx[2]);
    if (!kronrod7.allFinite()) throw std::runtime_error("lobatto: the integrand is not finite");
    const double tolerance = options.absolute_tolerance * (hi - lo) / length;
    const bool no_room = x[0] <= lo || hi <= x[4];  // the interval is at the floating-point resolution
    const Vector difference = kronrod7 - lobatto4;
    bool resolved = difference.template lpNorm<Eigen::Infinity>() <= tolerance || no_room;
    if (!resolved) {
      Vector lowest = f_lo.cwiseMin(f_hi), highest = f_lo.cwiseMax(f_hi);
      for (const Vector& v : fx) {
        lowest = lowest.cwiseMin(v);
        highest = highest.cwiseMax(v);
      }
      // Each component against the larger of its share of the tolerance and its rounding floor.
      const double rounding_per_spread =
          kResolutionFactor * std::numeric_limits<double>::epsilon() * std::max(std::abs(lo), std::abs(hi));
      resolved = (difference.cwiseAbs().array() <=
                  ((highest - lowest).array() * rounding_per_spread).max(tolerance))
                     .all();
    }
    if (resolved) {
      ++s.intervals;
      return kronrod7;
    }
    if (depth >= options.max_depth) throw std::runtime_error("lobatto: tolerance not met at the maximal depth");
    const double nodes[7] = {lo, x[0], x[1], x[2], x[3], x[4], hi};
    const Vector* values[7] = {&f_lo, &fx[0], &fx[1], &fx[2], &fx[3], &fx[4], &f_hi};
    Vector sum = Vector::Zero();
    for (int i = 0; i < 6; ++i) sum += self(self, nodes[i], nodes[i + 1], *values[i], *values[i + 1], depth + 1);
    return sum;
  };
  const Vector f_a = f(a), f_b = f(b);
  s.evaluations += 2;
  return step(step, a, b, f_a, f_b, 0);
}

}  // namespace hil::reconstruction
