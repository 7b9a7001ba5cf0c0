#include "hil/rig/shapes.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hil::rig {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * kPi;
// max of sin x (1 - cos x) over a period, reached at x = 2π/3: 3√3/4.
const double kSineNorm = 3.0 * std::sqrt(3.0) / 4.0;

// Cycloidal rise c(v) = v - sin(2πv)/(2π), v in [0, 1].
ShapeSample cycloidal_rise(double v) {
  const double w = kTwoPi * v;
  return {v - std::sin(w) / kTwoPi, 1.0 - std::cos(w), kTwoPi * std::sin(w)};
}

// A rise r(v) 0 -> 1 used twice: up over the first half-period, back down over the second (mirror).
template <typename Rise>
ShapeSample up_and_down(double u, Rise rise) {
  if (u < 0.5) {
    const ShapeSample r = rise(2.0 * u);
    return {r.value, 2.0 * r.d1, 4.0 * r.d2};
  }
  const ShapeSample r = rise(2.0 - 2.0 * u);
  return {r.value, -2.0 * r.d1, 4.0 * r.d2};
}
}  // namespace

LawShape law_shape_from_name(std::string_view name, std::string_view field) {
  if (name == "one_minus_cos") return LawShape::one_minus_cos;
  if (name == "sine") return LawShape::sine;
  if (name == "cycloidal") return LawShape::cycloidal;
  if (name == "minimum_jerk") return LawShape::minimum_jerk;
  throw std::invalid_argument(std::string(field) + ": unknown shape '" + std::string(name) +
                              "' (one_minus_cos, sine, cycloidal, minimum_jerk)");
}

std::string_view law_shape_name(LawShape shape) {
  switch (shape) {
    case LawShape::one_minus_cos: return "one_minus_cos";
    case LawShape::sine: return "sine";
    case LawShape::cycloidal: return "cycloidal";
    case LawShape::minimum_jerk: return "minimum_jerk";
  }
  return "unknown";
}

Eigen::Vector3d device_axis_from_name(std::string_view name, std::string_view field) {
  if (name == "x") return Eigen::Vector3d::UnitX();
  if (name == "y") return Eigen::Vector3d::UnitY();
  if (name == "z") return Eigen::Vector3d::UnitZ();
  throw std::invalid_argument(std::string(field) + ": unknown axis '" + std::string(name) + "' (x, y or z)");
}

ShapeSample minimum_jerk_rise(double v) {
  if (v <= 0.0) return {0.0, 0.0, 0.0};
  if (v >= 1.0) return {1.0, 0.0, 0.0};
  const double v2 = v * v, v3 = v2 * v;
  return {v3 * (10.0 - 15.0 * v + 6.0 * v2), 30.0 * v2 * (1.0 - v) * (1.0 - v),
          60.0 * v * (1.0 - v) * (1.0 - 2.0 * v)};
}

double minimum_jerk_rise_integral(double v) {
  if (v <= 0.0) return 0.0;
  if (v >= 1.0) return 0.5 + (v - 1.0);
  const double v4 = v * v * v * v;
  return v4 * (2.5 - 3.0 * v + v * v);
}

ShapeSample evaluate_law_shape(LawShape shape, double u) {
  if (!(u > 0.0) || u >= 1.0) {
    // The still ends; 1 - cos is the only shape whose acceleration is not zero there (right-continuous
    // at u = 0, as in MotionLawModel).
    if (shape == LawShape::one_minus_cos && u == 0.0) return {0.0, 0.0, 2.0 * kPi * kPi};
    return {0.0, 0.0, 0.0};
  }
  switch (shape) {
    case LawShape::one_minus_cos: {
      const double c = std::cos(kTwoPi * u), s = std::sin(kTwoPi * u);
      return {0.5 * (1.0 - c), kPi * s, 2.0 * kPi * kPi * c};
    }
    case LawShape::sine: {
      // s = (sin x - sin 2x / 2) / N, x = 2πu: a ±1 sine whose velocity cos x - cos 2x vanishes at x = 0, 2π.
      const double x = kTwoPi * u;
      const double k = 1.0 / kSineNorm;
      return {k * (std::sin(x) - 0.5 * std::sin(2.0 * x)), k * kTwoPi * (std::cos(x) - std::cos(2.0 * x)),
              k * kTwoPi * kTwoPi * (-std::sin(x) + 2.0 * std::sin(2.0 * x))};
    }
    case LawShape::cycloidal: return up_and_down(u, cycloidal_rise);
    case LawShape::minimum_jerk: return up_and_down(u, minimum_jerk_rise);
  }
  throw std::invalid_argument("law.shape: unknown shape");
}

ShapePeaks law_shape_peaks(LawShape shape) {
  switch (shape) {
    case LawShape::one_minus_cos: return {1.0, kPi, 2.0 * kPi * kPi};
    case LawShape::sine: {
      // |s'| peaks at x = π (cos x - cos 2x = -2); |s''| where 8c² - c - 4 = 0, c = cos x = (1 - √129)/16.
      const double c = (1.0 - std::sqrt(129.0)) / 16.0;
      const double s = std::sqrt(1.0 - c * c);
      const double d2 = std::abs(-s + 4.0 * s * c);
      return {1.0, kTwoPi * 2.0 / kSineNorm, kTwoPi * kTwoPi * d2 / kSineNorm};
    }
    case LawShape::cycloidal:
      // c'(1/2) = 2, max c'' = 2π at v = 1/4; times 2 and 4 for the half-period time scale.
      return {1.0, 4.0, 8.0 * kPi};
    case LawShape::minimum_jerk:
      // m'(1/2) = 15/8; max m'' = 10/√3 at v = (3 - √3)/6.
      return {1.0, 3.75, 40.0 / std::sqrt(3.0)};
  }
  throw std::invalid_argument("law.shape: unknown shape");
}

void PeriodicShape::validate(std::string_view prefix) const {
  const std::string p(prefix);
  if (!(frequency_hz > 0.0) || !std::isfinite(frequency_hz)) {
    throw std::invalid_argument(p + ".frequency_hz: must be > 0 and finite");
  }
  if (!(start_time_s >= 0.0) || !std::isfinite(start_time_s)) {
    throw std::invalid_argument(p + ".start_time_s: must be >= 0 and finite");
  }
  law_shape_peaks(shape);  // rejects an out-of-range enum value
}

double PeriodicShape::end_time_s() const {
  if (periods == 0) return std::numeric_limits<double>::infinity();
  return start_time_s + static_cast<double>(periods) / frequency_hz;
}

ShapeSample PeriodicShape::at(double t_s) const {
  const double cycles = (t_s - start_time_s) * frequency_hz;
  if (cycles < 0.0 || (periods != 0 && cycles >= static_cast<double>(periods))) return {};
  const ShapeSample s = evaluate_law_shape(shape, cycles - std::floor(cycles));
  return {s.value, s.d1 * frequency_hz, s.d2 * frequency_hz * frequency_hz};
}

}  // namespace hil::rig
