// Rest-to-rest law shapes with exact first and second derivatives (docs/motion-rig.md: shapes).
//
// Every shape is normalised over one period u in [0, 1]: s(0) = s(1) = 0 and s'(0) = s'(1) = 0, so a
// law built from it starts and ends still at its start pose. Independent of the proto enum so that the
// library can offer shapes before the wire contract names them.
#pragma once

#include <cstdint>
#include <string_view>

#include <Eigen/Dense>

#include "hil/rig/motion_law.hpp"

namespace hil::rig {

enum class LawShape {
  one_minus_cos,  // (1 - cos 2πu)/2: 0 -> 1 -> 0; starts with a step in acceleration
  sine,           // full-wave ±1 excursion, 0 -> +1 -> 0 -> -1 -> 0, still at both ends
  cycloidal,      // two cycloidal half-periods 0 -> 1 -> 0: zero acceleration at the ends and at the turn
  minimum_jerk,   // two quintic half-periods 0 -> 1 -> 0 (10v³ - 15v⁴ + 6v⁵): zero acceleration likewise
};

// Parses "one_minus_cos", "sine", "cycloidal", "minimum_jerk"; throws std::invalid_argument naming field.
LawShape law_shape_from_name(std::string_view name, std::string_view field = "law.shape");
std::string_view law_shape_name(LawShape shape);

// s(u), ds/du, d²s/du² for u in [0, 1] (values outside are clamped to the still ends).
ShapeSample evaluate_law_shape(LawShape shape, double u);

// Closed-form extremes over one period: max |s|, max |s'|, max |s''| (per unit amplitude and frequency).
struct ShapePeaks {
  double value = 0, d1 = 0, d2 = 0;
};
ShapePeaks law_shape_peaks(LawShape shape);

// One period or a repeated interval of a shape in time: still before start_time_s and after the last
// period. Derivatives are with respect to time (1/s, 1/s²).
struct PeriodicShape {
  LawShape shape = LawShape::one_minus_cos;
  double frequency_hz = 1.0;
  std::uint32_t periods = 1;  // 0: repeat forever
  double start_time_s = 0.0;

  // Throws std::invalid_argument naming the field (prefix + ".frequency_hz", ...).
  void validate(std::string_view prefix = "law") const;
  ShapeSample at(double t_s) const;
  double end_time_s() const;  // +infinity when periods == 0
};

// A device axis by name: "x", "y", "z" (unit vectors of the device frame). Throws
// std::invalid_argument naming field for anything else.
Eigen::Vector3d device_axis_from_name(std::string_view name, std::string_view field = "law.axis");

// The minimum-jerk rise m(v) = 10v³ - 15v⁴ + 6v⁵ on v in [0, 1] (0 below, 1 above) and its derivatives:
// the building block for smooth transitions elsewhere in the rig.
ShapeSample minimum_jerk_rise(double v);
// Its integral M(v) = ∫₀ᵛ m = 2.5v⁴ - 3v⁵ + v⁶ (M(1) = 1/2), continued linearly above 1.
double minimum_jerk_rise_integral(double v);

}  // namespace hil::rig
