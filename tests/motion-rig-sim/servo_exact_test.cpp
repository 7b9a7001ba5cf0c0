// The exact piecewise propagation of the servo plant (SolverMethod::exact) against closed forms and
// against CVODE at tight tolerances, its reference: open loop across the amplifier's kinks and the
// friction band, and the closed loop of the bench laws compared sample by sample (state and counts).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>

#include "hil/rig/servo.hpp"
#include "hil/rig/shapes.hpp"
#include "linear_servo.hpp"

namespace {

using namespace hil::rig;
constexpr double kPi = std::numbers::pi;

ServoOptions with_method(ServoOptions o, SolverMethod method) {
  o.solver.method = method;
  return o;
}

// CVODE as tight as double precision lets it be: the reference for the open-loop comparisons.
ServoOptions tight_cvode(ServoOptions o) {
  o.solver = {SolverMethod::bdf, 1e-13, 1e-15, 1e-13, 1'000'000};
  return o;
}

struct Difference {
  double theta_rad = 0, omega_rad_s = 0;
};

// Both plants from the same state under the same held-input sequence, compared at every sample end.
template <typename Input>
Difference open_loop_difference(const ServoOptions& o, double omega0_rad_s, int samples, Input input_v) {
  ServoPlant exact(with_method(o, SolverMethod::exact), 0.0, omega0_rad_s);
  ServoPlant reference(tight_cvode(o), 0.0, omega0_rad_s);
  Difference worst;
  for (int k = 0; k < samples; ++k) {
    const double u = input_v(k);
    exact.set_amplifier_input_v(u);
    reference.set_amplifier_input_v(u);
    exact.advance_to((k + 1) * 1e-4);
    reference.advance_to((k + 1) * 1e-4);
    worst.theta_rad = std::max(worst.theta_rad, std::abs(exact.motor_angle_rad() - reference.motor_angle_rad()));
    worst.omega_rad_s = std::max(worst.omega_rad_s, std::abs(exact.motor_rate_rad_s() - reference.motor_rate_rad_s()));
  }
  return worst;
}

// Viscous friction only and no limit in reach: ω' = (Kt·i − b·ω)/J, θ and ω in closed form.
TEST(ServoExact, HeldInputSequenceMatchesTheClosedForm) {
  const ServoOptions o = hil::test::linear_servo_options();
  ServoPlant plant(with_method(o, SolverMethod::exact));
  const double j = total_inertia_kg_m2(o), b = o.friction.viscous_nm_s_per_rad;
  double theta = 0, omega = 0, worst_theta = 0, worst_omega = 0;
  for (int k = 0; k < 3000; ++k) {
    const double current_a = (k / 250) % 2 == 0 ? 2.0 + std::sin(0.01 * k) : -1.5;
    plant.set_amplifier_input_v(current_a / o.amplifier.gain_a_per_v);
    plant.advance_to((k + 1) * 1e-4);
    // The closed form in long double, from the previous exact state.
    const long double w_end = static_cast<long double>(o.motor.kt_nm_per_a * current_a / b);
    const long double tau = static_cast<long double>(j / b), decay = std::exp(-1e-4L / tau);
    theta = static_cast<double>(theta + w_end * 1e-4L + (omega - w_end) * tau * (1.0L - decay));
    omega = static_cast<double>(w_end + (omega - w_end) * decay);
    worst_theta = std::max(worst_theta, std::abs(plant.motor_angle_rad() - theta) / std::max(1.0, std::abs(theta)));
    worst_omega = std::max(worst_omega, std::abs(plant.motor_rate_rad_s() - omega) / std::max(1.0, std::abs(omega)));
  }
  std::printf("exact against the closed form: theta %.3g, omega %.3g (relative)\n", worst_theta, worst_omega);
  EXPECT_LT(worst_theta, 1e-13);
  EXPECT_LT(worst_omega, 1e-13);
  EXPECT_EQ(plant.solver_steps(), 3000);  // one closed-form piece per interval: no kink in reach
}

// Full command from rest: the current limit, then the supply against the back-EMF (a kink where
// (Vs − Ke·ω)/R falls below I_lim), then the equilibrium Kt·(Vs − Ke·ω)/R = b·ω + Tc.
TEST(ServoExact, SwitchesAtTheCurrentLimitAndTheSupplyAsCvodeDoes) {
  const ServoOptions o = default_rotary_servo();
  const Difference d = open_loop_difference(o, 0.0, 2000, [](int) { return 10.0; });
  std::printf("saturated start against tight CVODE: theta %.3g rad, omega %.3g rad/s\n", d.theta_rad, d.omega_rad_s);
  EXPECT_LT(d.theta_rad, 1e-11);
  EXPECT_LT(d.omega_rad_s, 1e-10);

  ServoPlant plant(with_method(o, SolverMethod::exact));
  plant.set_amplifier_input_v(10.0);
  plant.advance_to(2.0);  // 50 time constants J/(b + Kt·Ke/R) of the supply-limited regime
  const double kt = o.motor.kt_nm_per_a, ke = o.motor.ke_v_s_per_rad, r = o.motor.resistance_ohm;
  const double omega_eq = (kt * o.amplifier.supply_v / r - o.friction.coulomb_nm) /
                          (kt * ke / r + o.friction.viscous_nm_s_per_rad);
  EXPECT_NEAR(plant.motor_rate_rad_s(), omega_eq, 1e-12 * omega_eq);
  // Reversing at full speed: the negative limit against a back-EMF that adds to the supply.
  const Difference reversal = open_loop_difference(
      o, omega_eq, 2000, [](int k) { return k < 1000 ? -10.0 : (k % 3 == 0 ? 4.0 : -7.0); });
  std::printf("reversal against tight CVODE: theta %.3g rad, omega %.3g rad/s\n", reversal.theta_rad,
              reversal.omega_rad_s);
  // At 120 rad/s: 1e-10 relative, CVODE's own error where the right-hand side has kinks (measured 1.1e-9).
  EXPECT_LT(reversal.theta_rad, 1e-9);
  EXPECT_LT(reversal.omega_rad_s, 1e-8);
}

// Coasting down through the friction band to rest, and creeping inside it with a command below
// the Coulomb torque: the smoothed tanh, where the plant is not affine.
TEST(ServoExact, FollowsTheSmoothedFrictionInsideItsBandAsCvodeDoes) {
  const ServoOptions o = default_rotary_servo();
  const Difference coast = open_loop_difference(o, 3.0, 3000, [](int) { return 0.0; });
  std::printf("coasting through the band against tight CVODE: theta %.3g rad, omega %.3g rad/s\n", coast.theta_rad,
              coast.omega_rad_s);
  EXPECT_LT(coast.theta_rad, 1e-12);
  EXPECT_LT(coast.omega_rad_s, 1e-11);
  // Ka·Kt·u against Tc = 2e-3 N·m: 0.6 Tc, then −1.4 Tc (through zero), alternating every 5 ms.
  const Difference creep = open_loop_difference(o, 0.0, 3000, [](int k) { return (k / 50) % 2 ? 3e-3 : -7e-3; });
  std::printf("creeping in the band against tight CVODE: theta %.3g rad, omega %.3g rad/s\n", creep.theta_rad,
              creep.omega_rad_s);
  EXPECT_LT(creep.theta_rad, 1e-12);
  EXPECT_LT(creep.omega_rad_s, 1e-11);
}

struct ClosedLoopComparison {
  Difference worst;                     // up to the first sample where the counts differ
  std::int64_t count_mismatches = 0;    // samples where the encoder counts differ
  std::int64_t first_mismatch = -1;     // sample index, -1 if none
  double first_mismatch_edge_distance = 0;  // the reference's distance to a count edge there, counts
  std::int64_t samples = 0;
  double worst_position_error = 0;      // the exact run's tracking error, output units
};

// The same servo and law run exactly and with tight CVODE, compared at every controller sample: the
// motor state and the encoder count the controller reads. Once a count differs the two loops apply
// different commands, so the state is compared up to the first differing count only.
ClosedLoopComparison compare_closed_loop(const ServoOptions& o, const AxisLaw& law, std::int64_t end_ns) {
  ServoAxis exact(with_method(o, SolverMethod::exact), law.commanded());
  ServoAxis reference(tight_cvode(o), law.commanded());
  const double per_rad = output_per_motor_rad(o), counts_per_rad = o.encoder.counts_per_rev / (2.0 * kPi);
  const double zero_rad = law.at(0.0).position / per_rad;
  auto counts = [&](const AxisSample& s) { return (s.position / per_rad - zero_rad) * counts_per_rad; };
  ClosedLoopComparison c;
  for (std::int64_t t = 0; t <= end_ns; t += o.controller.sample_period_ns, ++c.samples) {
    exact.advance_to(t);
    reference.advance_to(t);
    const AxisSample a = exact.sample(), b = reference.sample();
    c.worst_position_error = std::max(c.worst_position_error, std::abs(a.position - a.commanded_position));
    if (std::llround(counts(a)) != std::llround(counts(b))) {
      if (c.count_mismatches++ == 0) {
        c.first_mismatch = c.samples;
        c.first_mismatch_edge_distance = std::abs(std::abs(counts(b) - std::trunc(counts(b))) - 0.5);
      }
    }
    if (c.count_mismatches > 0) continue;
    c.worst.theta_rad = std::max(c.worst.theta_rad, std::abs(a.position - b.position) / per_rad);
    c.worst.omega_rad_s = std::max(c.worst.omega_rad_s, std::abs(a.rate - b.rate) / per_rad);
  }
  std::printf("%lld of %lld counts differ (first at sample %lld, %.3g counts from an edge); before it theta %.3g "
              "rad, omega %.3g rad/s\n",
              static_cast<long long>(c.count_mismatches), static_cast<long long>(c.samples),
              static_cast<long long>(c.first_mismatch), c.first_mismatch_edge_distance, c.worst.theta_rad,
              c.worst.omega_rad_s);
  return c;
}

// Measured over 4 s of each bench law: no count differs, and the motor state stays within 6e-8 rad
// (1e-5 counts) and 1e-8 rad/s of tight CVODE. The bounds below leave a factor of 15 and 100; a count
// may only differ where the reference sits within that state bound of a count edge.
void expect_agreement(const ClosedLoopComparison& c) {
  constexpr double kThetaBoundRad = 1e-6, kOmegaBoundRadS = 1e-6;
  EXPECT_LT(c.worst.theta_rad, kThetaBoundRad);
  EXPECT_LT(c.worst.omega_rad_s, kOmegaBoundRadS);
  if (c.count_mismatches > 0) {
    EXPECT_LT(c.first_mismatch_edge_distance, kThetaBoundRad * 1000.0 / (2.0 * kPi))
        << "a count differs away from an edge";
  }
  EXPECT_LE(c.count_mismatches, c.samples / 1000);
}

TEST(ServoExact, ClosedLoopOfTheRotaryBenchLawAgreesWithCvode) {
  const AxisLaw law{60.0 * kPi / 180.0, PeriodicShape{LawShape::one_minus_cos, 1.0, 0, 0.0}};
  const ClosedLoopComparison c = compare_closed_loop(default_rotary_servo(), law, 4'000'000'000);
  expect_agreement(c);
  EXPECT_LT(c.worst_position_error * 180.0 / kPi, 2e-2);
}

TEST(ServoExact, ClosedLoopOfTheLinearBenchLawAgreesWithCvode) {
  const AxisLaw law{0.5, PeriodicShape{LawShape::one_minus_cos, 1.0, 0, 0.0}};
  const ClosedLoopComparison c = compare_closed_loop(default_linear_servo(), law, 4'000'000'000);
  expect_agreement(c);
  EXPECT_LT(c.worst_position_error, 1e-3);
}

}  // namespace
