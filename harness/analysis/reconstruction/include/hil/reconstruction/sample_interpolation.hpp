// Interpolation of a vector-valued signal known only at its sample instants (the device's ω and a′).
//
// Between samples the reconstruction needs ω(t) and a′(t) at whatever instants the integrator asks for.
// At the device's 200 Hz a 1-Hz motion has 200 samples per period, and the interpolation error, not the
// integrator's order, sets the floor: linear interpolation errs by h²/8·|ẍ| (about 4e-4 rad/s on the
// paper's rotation), the not-a-knot cubic spline by (5/384)·h⁴·|x⁗| (about 4e-8 rad/s). The spline is the
// default; linear and zero-order hold stay as options to measure that difference (docs/reconstruction.md).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Dense>

namespace hil::reconstruction {

enum class Interpolation { zero_order_hold, linear, cubic_spline };

// The value at t inside the interval [t0, t1) between samples y0 and y1 (knot slopes s0, s1: the cubic
// spline only): the one evaluation of SampleInterpolant and StreamedRecordInterpolant.
inline Eigen::Vector3d interpolate_in_interval(Interpolation kind, double t0, double t1, const Eigen::Vector3d& y0,
                                               const Eigen::Vector3d& y1, const Eigen::Vector3d& s0,
                                               const Eigen::Vector3d& s1, double t_s) {
  const double h = t1 - t0;
  const double u = (t_s - t0) / h;
  switch (kind) {
    case Interpolation::zero_order_hold:
      return y0;
    case Interpolation::linear:
      return (1.0 - u) * y0 + u * y1;
    case Interpolation::cubic_spline: {
      // Cubic Hermite form with the spline's knot slopes.
      const double u2 = u * u, u3 = u2 * u;
      return (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * h * s0 + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * h * s1;
    }
  }
  return y0;
}

class SampleInterpolant {
 public:
  // t_s strictly increasing, values[i] at t_s[i]; at least one sample. Throws std::invalid_argument.
  // Cubic spline with fewer than 4 samples falls back to linear.
  SampleInterpolant(std::vector<double> t_s, std::vector<Eigen::Vector3d> values, Interpolation kind);

  // The value at t; outside [t_first, t_last] the end values are held (the signal is not extrapolated).
  Eigen::Vector3d at(double t_s) const;

  double t_first_s() const { return t_.front(); }
  const std::vector<double>& times() const { return t_; }
  double t_last_s() const { return t_.back(); }
  Interpolation kind() const { return kind_; }

 private:
  std::size_t interval_of(double t_s) const;

  std::vector<double> t_;
  std::vector<Eigen::Vector3d> y_;
  std::vector<Eigen::Vector3d> slope_;  // dy/dt at each knot (cubic spline only)
  Interpolation kind_;
  mutable std::size_t last_interval_ = 0;  // integrators ask for nearby instants: start the search here
};

}  // namespace hil::reconstruction
