#include "hil/device/butterworth.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

namespace hil::device {
namespace {

void require_positive_finite(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("SallenKeyLowPass: ") + name + " must be finite and > 0, got " +
                                std::to_string(value));
  }
}

}  // namespace

SallenKeyLowPass::SallenKeyLowPass(double cutoff_hz, double q, std::int64_t step_ns)
    : cutoff_hz_(cutoff_hz), q_(q), step_ns_(step_ns) {
  require_positive_finite(cutoff_hz, "cutoff_hz");
  require_positive_finite(q, "q");
  if (step_ns <= 0) {
    throw std::invalid_argument("SallenKeyLowPass: step_ns must be > 0, got " + std::to_string(step_ns));
  }
  step_s_ = static_cast<double>(step_ns) * 1e-9;
  w0_rad_s_ = 2.0 * std::numbers::pi * cutoff_hz;
  discretisation_ = discretise(state_matrix(), input_matrix(), step_s_);

  const Eigen::Matrix2d& phi = discretisation_.phi;
  const Eigen::Vector2d slope = discretisation_.gamma1 / step_s_;
  phi00_ = phi(0, 0);
  phi01_ = phi(0, 1);
  phi10_ = phi(1, 0);
  phi11_ = phi(1, 1);
  deviation_slope_ = slope(0) - 1.0;
  velocity_slope_ = slope(1);
}

void SallenKeyLowPass::reset_steady(double u) {
  e_ = 0.0;
  v_ = 0.0;
  u_prev_ = u;
  y_ = u;
}

void SallenKeyLowPass::reset_at_rest(double rest_u, double first_u) {
  // Steady at rest_u (y = rest_u, y' = 0), with the input already at first_u: e = y − u_prev.
  e_ = rest_u - first_u;
  v_ = 0.0;
  u_prev_ = first_u;
  y_ = rest_u;
}

void SallenKeyLowPass::continue_from(const SallenKeyLowPass& other) {
  e_ = other.e_;
  v_ = other.v_ * (other.w0_rad_s_ / w0_rad_s_);
  u_prev_ = other.u_prev_;
  y_ = other.y_;
}

std::complex<double> SallenKeyLowPass::analytic_response(double f_hz) const {
  const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f_hz);
  const double w0_sq = w0_rad_s_ * w0_rad_s_;
  return w0_sq / (s * s + (w0_rad_s_ / q_) * s + w0_sq);
}

// For x'' + b x' + c x = c u driven by white noise of unit two-sided PSD the output variance is c / (2b)
// (Lyapunov equation), here w0 Q / 2 = ∫ |H(jω)|² dω / 2π over all ω; half of it, per Hz, is π Q fc / 2.
double SallenKeyLowPass::noise_bandwidth_hz() const { return std::numbers::pi * q_ * cutoff_hz_ / 2.0; }

Eigen::Matrix2d SallenKeyLowPass::state_matrix() const {
  Eigen::Matrix2d a;
  a << 0.0, w0_rad_s_, -w0_rad_s_, -w0_rad_s_ / q_;
  return a;
}

Eigen::Vector2d SallenKeyLowPass::input_matrix() const { return Eigen::Vector2d(0.0, w0_rad_s_); }

FohDiscretisation SallenKeyLowPass::discretise(const Eigen::Matrix2d& a, const Eigen::Vector2d& b,
                                               double step_s) {
  // The augmented system z' = M z / h, z = [x, u, u'h], integrated over one step, carries a ramp input.
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.block<2, 2>(0, 0) = a * step_s;
  m.block<2, 1>(0, 2) = b * step_s;
  m(2, 3) = 1.0;
  const Eigen::Matrix4d e = m.exp();
  FohDiscretisation d;
  d.phi = e.block<2, 2>(0, 0);
  d.gamma0 = e.block<2, 1>(0, 2);
  d.gamma1 = e.block<2, 1>(0, 3) * step_s;
  return d;
}

}  // namespace hil::device
