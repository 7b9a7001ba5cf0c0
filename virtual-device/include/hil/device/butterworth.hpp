// The Sallen-Key low-pass of each analog chain, as an exactly discretised continuous-time model.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <cstdint>

namespace hil::device {

// Exact discretisation of x' = A x + B u over one step h for an input that is linear within the step
// (first-order hold through the grid values u_k, u_{k+1}):
//   x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k) / h.
struct FohDiscretisation {
  Eigen::Matrix2d phi;     // e^{Ah}
  Eigen::Vector2d gamma0;  // ∫_0^h e^{A(h-s)} B ds
  Eigen::Vector2d gamma1;  // ∫_0^h e^{A(h-s)} B s ds (unit: s times gamma0's)
};

// H(s) = w0² / (s² + (w0/Q) s + w0²): the unity-gain Sallen-Key cell; Butterworth for Q = 1/√2.
// State x = [y, y'/w0] (both in volts, which keeps A well scaled). Output y = x[0].
class SallenKeyLowPass {
 public:
  // Throws std::invalid_argument naming the parameter: cutoff_hz and q finite and > 0, step_ns > 0.
  SallenKeyLowPass(double cutoff_hz, double q, std::int64_t step_ns);

  // DC steady state for a constant input u: y = u, y' = 0, and u is the previous grid value.
  void reset_steady(double u);
  // Steady for a constant input rest_u that jumps to first_u at this instant (the first grid value):
  // the next step's first-order hold starts from first_u, the state from rest.
  void reset_at_rest(double rest_u, double first_u);

  // Advances one step to the next grid point, where the input is u_next; returns the output there.
  // x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k) / h, written for the state e = y - u_k, v:
  //   e_{k+1} = phi00 e + phi01 v + ((gamma1/h)_0 - 1) (u_{k+1} - u_k),
  //   v_{k+1} = phi10 e + phi11 v +  (gamma1/h)_1      (u_{k+1} - u_k),   y_{k+1} = u_{k+1} + e_{k+1},
  // using gamma0 = -(phi - I) e1 (exact, since A e1 = -B). A constant input is then a fixed point whatever
  // the rounding of the coefficients (DC gain exactly 1), and the small deviation e keeps full precision.
  double step(double u_next) {
    const double du = u_next - u_prev_;
    const double e = phi00_ * e_ + phi01_ * v_ + deviation_slope_ * du;
    const double v = phi10_ * e_ + phi11_ * v_ + velocity_slope_ * du;
    e_ = e;
    v_ = v;
    u_prev_ = u_next;
    y_ = u_next + e;
    return y_;
  }

  double output() const { return y_; }

  // Takes over `other`'s state for a cell whose parts changed (a capacitor drifting): the output y and its
  // slope y' stay continuous (the state v = y'/w0 is rescaled by the ratio of the cut-offs), the
  // coefficients are this cell's.
  void continue_from(const SallenKeyLowPass& other);

  // The continuous H(j 2π f_hz).
  std::complex<double> analytic_response(double f_hz) const;

  // ∫_0^∞ |H(j2πf)|² df = π Q fc / 2 (= fc (π/4)/sin(π/4) for Q = 1/√2): the one-sided
  // noise-equivalent bandwidth, in Hz.
  double noise_bandwidth_hz() const;

  double cutoff_hz() const { return cutoff_hz_; }
  double q() const { return q_; }
  std::int64_t step_ns() const { return step_ns_; }
  double step_s() const { return step_s_; }

  // The continuous model (x = [y, y'/w0]) and its discretisation, as computed in the constructor.
  Eigen::Matrix2d state_matrix() const;
  Eigen::Vector2d input_matrix() const;
  const FohDiscretisation& discretisation() const { return discretisation_; }

  // phi, gamma0, gamma1 from one matrix exponential of the augmented block matrix
  //   M = [[A h, B h, 0], [0, 0, 1], [0, 0, 0]]:  e^M = [[phi, gamma0, gamma1 / h], [0, 1, 1], [0, 0, 1]].
  static FohDiscretisation discretise(const Eigen::Matrix2d& a, const Eigen::Vector2d& b, double step_s);

 private:
  double cutoff_hz_;
  double q_;
  std::int64_t step_ns_;
  double step_s_;
  double w0_rad_s_;
  FohDiscretisation discretisation_;

  // Coefficients of step().
  double phi00_, phi01_, phi10_, phi11_;
  double deviation_slope_;  // (gamma1 / h)_0 - 1
  double velocity_slope_;   // (gamma1 / h)_1

  double e_ = 0.0;       // y - u_prev, V
  double v_ = 0.0;       // y' / w0, V
  double u_prev_ = 0.0;  // input at the current grid point, V
  double y_ = 0.0;       // output at the current grid point, V
};

}  // namespace hil::device
