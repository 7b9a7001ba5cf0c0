// The servo plant's right-hand side, and its exact propagation over one held input: between the
// controller's samples the plant is a scalar ODE in ω (θ is its integral), affine in ω on each interval
// between the amplifier's kinks and outside the Coulomb friction's smoothing band, so each such piece
// is propagated in closed form (the 2×2 matrix exponential of the piece) and switched at the kink or
// band edge, whose crossing time is found in closed form too. Inside the band (|ω| < 20·ω_s, where
// tanh(ω/ω_s) is not ±1 in double precision) the ODE is smooth and nonlinear: it is propagated by small
// classical Runge-Kutta steps, and a crossing out of the band is found by bisection on the step length.
// docs/motion-rig.md (integration) gives the method and its agreement with CVODE.
#pragma once

#include <array>

#include "hil/rig/servo.hpp"

namespace hil::rig::detail {

// J·dω/dt = Kt·i(i_cmd, ω) − b·ω − Tc·tanh(ω/ω_s) with the amplifier's clamp (servo.hpp).
struct ServoDynamics {
  double kt_nm_per_a = 0, inertia_kg_m2 = 0, resistance_ohm = 0, ke_v_s_per_rad = 0, supply_v = 0;
  double current_limit_a = 0;  // min(amplifier limit, Ka·command limit)
  double viscous_nm_s_per_rad = 0, coulomb_nm = 0, coulomb_smoothing_rad_s = 0;

  // Throws std::invalid_argument as validate(options) does.
  static ServoDynamics of(const ServoOptions& options);
  // The current the amplifier delivers for the commanded current at motor rate ω.
  double current_a(double commanded_a, double omega_rad_s) const;
  // dω/dt at ω with the commanded current held.
  double acceleration(double commanded_a, double omega_rad_s) const;
};

// Half-width of the friction band in rad/s: outside it tanh(ω/ω_s) differs from ±1 by less than
// 2·e⁻⁴⁰ ≈ 8.5e-18, below double precision.
double friction_band_rad_s(const ServoDynamics& d);

struct PlantState {
  double theta_rad = 0, omega_rad_s = 0;
};

// Propagates (θ, ω) over duration_s >= 0 with commanded_a held. Returns the number of pieces the
// interval was split into (closed-form pieces plus Runge-Kutta steps inside the friction band).
long propagate_exactly(const ServoDynamics& d, double commanded_a, double duration_s, PlantState& state);

// φ1(z) = (e^z − 1)/z and φ2(z) = (e^z − 1 − z)/z², accurate to a few ulp for every z (series near 0).
double phi1(double z);
double phi2(double z);

}  // namespace hil::rig::detail
