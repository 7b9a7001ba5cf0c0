// The DMC-1410 servo: the default (exact) integration and CVODE against closed forms, closed-loop
// tracking at the paper's maximal bench laws, saturation, and parameter checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hil/rig/servo.hpp"
#include "hil/rig/motion_law.hpp"
#include "hil/rig/shapes.hpp"
#include "linear_servo.hpp"

namespace {

using namespace hil::rig;
constexpr double kPi = std::numbers::pi;
constexpr double kRadToDeg = 180.0 / kPi;

// The linear plant with CVODE's tolerances tightened for the comparison with its closed form.
ServoOptions linear_ode_options() {
  ServoOptions o = hil::test::linear_servo_options();
  o.solver.relative_tolerance = 1e-12;
  o.solver.absolute_tolerance_rad = 1e-14;
  o.solver.absolute_tolerance_rad_s = 1e-14;
  return o;
}

// Closed form over one interval of constant current from (θ0, ω0).
struct OpenLoopState {
  double theta_rad, omega_rad_s;
};
OpenLoopState open_loop(const ServoOptions& o, double current_a, OpenLoopState s0, double dt_s) {
  const double j = total_inertia_kg_m2(o), b = o.friction.viscous_nm_s_per_rad;
  const double omega_final = o.motor.kt_nm_per_a * current_a / b;
  const double tau = j / b;
  const double decay = std::exp(-dt_s / tau);
  return {s0.theta_rad + omega_final * dt_s + (s0.omega_rad_s - omega_final) * tau * (1.0 - decay),
          omega_final + (s0.omega_rad_s - omega_final) * decay};
}

TEST(ServoPlant, OpenLoopCurrentStepMatchesClosedFormTo1e9) {
  const ServoOptions o = linear_ode_options();
  const double current_a = 1.0;
  ServoPlant plant(o);
  plant.set_amplifier_input_v(current_a / o.amplifier.gain_a_per_v);
  double worst_omega = 0, worst_theta = 0;
  for (int k = 1; k <= 400; ++k) {
    const double t = 0.005 * k;  // to 2 s, about one mechanical time constant J/b
    plant.advance_to(t);
    // ω(t) = (Kt i / b)(1 − e^{−bt/J}), θ(t) = (Kt i / b)(t − (J/b)(1 − e^{−bt/J})).
    const OpenLoopState exact = open_loop(o, current_a, {0.0, 0.0}, t);
    worst_omega = std::max(worst_omega, std::abs(plant.motor_rate_rad_s() / exact.omega_rad_s - 1.0));
    worst_theta = std::max(worst_theta, std::abs(plant.motor_angle_rad() / exact.theta_rad - 1.0));
  }
  std::printf("open loop, 1 A step: worst relative error omega %.3g, theta %.3g\n", worst_omega, worst_theta);
  EXPECT_LT(worst_omega, 1e-9);
  EXPECT_LT(worst_theta, 1e-9);
  EXPECT_NEAR(plant.motor_current_a(), current_a, 1e-15);
}

TEST(ServoPlant, HeldInputRestartedAtEverySampleMatchesClosedForm) {
  // A zero-order-hold current sequence at the 0.1 ms servo period: the integration must not smear the
  // discontinuities.
  const ServoOptions o = linear_ode_options();
  ServoPlant plant(o);
  OpenLoopState exact{0.0, 0.0};
  double worst_theta = 0, worst_omega = 0, scale_theta = 0, scale_omega = 0;
  const double dt = 1e-4;
  for (int k = 0; k < 3000; ++k) {
    const double current_a = (k / 250) % 2 == 0 ? 2.0 + std::sin(0.01 * k) : -1.5;
    plant.set_amplifier_input_v(current_a / o.amplifier.gain_a_per_v);
    plant.advance_to((k + 1) * dt);
    exact = open_loop(o, current_a, exact, dt);
    scale_theta = std::max(scale_theta, std::abs(exact.theta_rad));
    scale_omega = std::max(scale_omega, std::abs(exact.omega_rad_s));
    worst_theta = std::max(worst_theta, std::abs(plant.motor_angle_rad() - exact.theta_rad));
    worst_omega = std::max(worst_omega, std::abs(plant.motor_rate_rad_s() - exact.omega_rad_s));
  }
  // Relative to the range each state covers over the run.
  const double worst = std::max(worst_theta / scale_theta, worst_omega / scale_omega);
  std::printf("zero-order-hold sequence: worst error relative to the range %.3g\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(ServoPlant, AmplifierSaturatesAtTheSupplyAgainstBackEmf) {
  // Full command: the current is capped, then falls as the back-EMF eats the 12 V supply; the motor
  // settles where Kt·(Vs − Ke·ω)/R = b·ω + Tc.
  ServoOptions o = default_rotary_servo();
  ServoPlant plant(o);
  plant.set_amplifier_input_v(10.0);
  plant.advance_to(1e-3);
  const double headroom_a = (o.amplifier.supply_v - o.motor.ke_v_s_per_rad * plant.motor_rate_rad_s()) /
                            o.motor.resistance_ohm;
  EXPECT_NEAR(plant.motor_current_a(), std::min(o.amplifier.current_limit_a, headroom_a), 1e-12);
  plant.advance_to(1.0);
  const double kt = o.motor.kt_nm_per_a, ke = o.motor.ke_v_s_per_rad, r = o.motor.resistance_ohm;
  const double omega_eq = (kt * o.amplifier.supply_v / r - o.friction.coulomb_nm) /
                          (kt * ke / r + o.friction.viscous_nm_s_per_rad);
  EXPECT_NEAR(plant.motor_rate_rad_s(), omega_eq, 1e-6 * omega_eq);
  EXPECT_LT(plant.motor_current_a(), o.amplifier.current_limit_a);
}

struct TrackingResult {
  double max_error = 0, rms_error = 0, max_current_a = 0, final_rate = 0, final_error = 0;
};

TrackingResult run_law(const ServoOptions& o, double amplitude, LawShape shape = LawShape::one_minus_cos) {
  const PeriodicShape law_shape{shape, 1.0, 1, 0.1};
  CommandedLaw law = [&](double t) {
    const ShapeSample s = law_shape.at(t);
    return AxisCommand{amplitude * s.value, amplitude * s.d1, amplitude * s.d2};
  };
  check_law_within_reach(o, law, 0.0, 1.5);
  ServoAxis axis(o, law);
  // Every controller sample: the worst instant is not missed.
  const auto samples = axis.track_until(1'500'000'000, o.controller.sample_period_ns);
  TrackingResult r;
  double ss = 0;
  for (const AxisSample& s : samples) {
    const double e = s.position - s.commanded_position;
    r.max_error = std::max(r.max_error, std::abs(e));
    ss += e * e;
    r.max_current_a = std::max(r.max_current_a, std::abs(s.motor_current_a));
  }
  r.rms_error = std::sqrt(ss / static_cast<double>(samples.size()));
  r.final_rate = samples.back().rate;
  r.final_error = samples.back().position - samples.back().commanded_position;
  return r;
}

TEST(ServoAxis, RotaryTableTracks60Deg1HzWithinThePapersRigFigure) {
  const ServoOptions o = default_rotary_servo();
  const TrackingResult r = run_law(o, 60.0 * kPi / 180.0);
  std::printf("rotation 60 deg 1 Hz (1 - cos), payload %.3g kg m^2, gear %.0f:1: max error %.4f deg, rms %.4f deg, "
              "peak current %.2f A\n",
              o.transmission.payload_inertia_kg_m2, o.transmission.gear_ratio, r.max_error * kRadToDeg,
              r.rms_error * kRadToDeg, r.max_current_a);
  EXPECT_LT(r.max_error * kRadToDeg, 2e-2);
  EXPECT_LT(r.rms_error * kRadToDeg, 1e-2);
  EXPECT_LT(r.max_current_a, o.amplifier.current_limit_a);
  // Ends still at the start pose, within the encoder's resolution at the output.
  EXPECT_LT(std::abs(r.final_error) * kRadToDeg, 2e-2);
  EXPECT_LT(std::abs(r.final_rate) * kRadToDeg, 1.0);
}

TEST(ServoAxis, RotaryTableTracksEveryShapeAt60Deg1Hz) {
  const ServoOptions o = default_rotary_servo();
  // The sine's ±60 deg excursion peaks at 8π/(3√3)·A·f = 290 deg/s, beyond the table's reach (the
  // reach test rejects it); it runs here at 20 deg, where the voltage it needs leaves the loop headroom.
  for (const LawShape shape : {LawShape::sine, LawShape::cycloidal, LawShape::minimum_jerk}) {
    const double amplitude_deg = shape == LawShape::sine ? 20.0 : 60.0;
    const TrackingResult r = run_law(o, amplitude_deg * kPi / 180.0, shape);
    std::printf("rotation %.0f deg 1 Hz (%s): max error %.4f deg, rms %.4f deg\n", amplitude_deg,
                std::string(law_shape_name(shape)).c_str(), r.max_error * kRadToDeg, r.rms_error * kRadToDeg);
    EXPECT_LT(r.max_error * kRadToDeg, 2e-2) << law_shape_name(shape);
  }
}

TEST(ServoAxis, LinearAxisTracks05m1HzWithinThePapersRigFigure) {
  const ServoOptions o = default_linear_servo();
  const TrackingResult r = run_law(o, 0.5);
  std::printf("translation 0.5 m 1 Hz (1 - cos), carriage %.2f kg, drive %.3f m/rad: max error %.3g m, rms %.3g m, "
              "peak current %.2f A\n",
              o.transmission.payload_mass_kg, o.transmission.drive_ratio_m_per_rad, r.max_error, r.rms_error,
              r.max_current_a);
  EXPECT_LT(r.max_error, 1e-3);
  EXPECT_LT(r.rms_error, 5e-4);
  EXPECT_LT(std::abs(r.final_error), 1e-3);
}

TEST(ServoAxis, StartsStillAtTheLawsStartPosition) {
  const ServoOptions o = default_rotary_servo();
  CommandedLaw still = [](double) { return AxisCommand{0.3, 0.0, 0.0}; };
  ServoAxis axis(o, still);
  const auto samples = axis.track_until(50'000'000, 1'000'000);
  for (const AxisSample& s : samples) {
    EXPECT_NEAR(s.position, 0.3, 1e-12);
    EXPECT_NEAR(s.rate, 0.0, 1e-12);
  }
}

void expect_invalid(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(ServoOptions, BadParametersAreRejectedNamingTheField) {
  ServoOptions o = default_rotary_servo();
  o.motor.kt_nm_per_a = -0.1;
  expect_invalid([&] { validate(o); }, "servo.motor.kt_nm_per_a");
  o = default_rotary_servo();
  o.transmission.gear_ratio = 0.0;
  expect_invalid([&] { ServoPlant p(o); }, "servo.transmission.gear_ratio");
  o = default_linear_servo();
  o.transmission.drive_ratio_m_per_rad = -1.0;
  expect_invalid([&] { validate(o); }, "servo.transmission.drive_ratio_m_per_rad");
  o = default_rotary_servo();
  o.controller.pl = 1.0;
  expect_invalid([&] { validate(o); }, "servo.controller.pl");
  o = default_rotary_servo();
  o.controller.sample_period_ns = 0;
  expect_invalid([&] { validate(o); }, "servo.controller.sample_period_ns");
  o = default_rotary_servo();
  o.solver.method = static_cast<SolverMethod>(7);
  expect_invalid([&] { ServoPlant p(o); }, "servo.solver.method");
}

TEST(ServoOptions, LawBeyondTheMotorsReachIsRejectedNamingTheField) {
  const ServoOptions o = default_rotary_servo();
  const ServoReach reach = servo_reach(o);
  // A constant rate above the no-load speed at the supply.
  CommandedLaw too_fast = [&](double t) { return AxisCommand{1.2 * reach.max_rate * t, 1.2 * reach.max_rate, 0.0}; };
  expect_invalid([&] { check_law_within_reach(o, too_fast, 0.0, 1.0, "law"); }, "law.rate");
  // 60 deg at 20 Hz: an acceleration beyond the current limit.
  const double a = 60.0 * kPi / 180.0;
  const PeriodicShape fast{LawShape::one_minus_cos, 20.0, 1, 0.0};
  CommandedLaw too_hard = [&](double t) {
    const ShapeSample s = fast.at(t);
    return AxisCommand{a * s.value, a * s.d1, a * s.d2};
  };
  expect_invalid([&] { check_law_within_reach(o, too_hard, 0.0, 0.05, "rotation"); }, "rotation.acceleration");
  // The paper's maximal bench laws are within reach.
  const PeriodicShape bench{LawShape::one_minus_cos, 1.0, 1, 0.0};
  CommandedLaw bench_law = [&](double t) {
    const ShapeSample s = bench.at(t);
    return AxisCommand{a * s.value, a * s.d1, a * s.d2};
  };
  EXPECT_NO_THROW(check_law_within_reach(o, bench_law, 0.0, 1.0));
  const PeriodicShape sine{LawShape::sine, 1.0, 1, 0.0};
  CommandedLaw sine_law = [&](double t) {
    const ShapeSample s = sine.at(t);
    return AxisCommand{a * s.value, a * s.d1, a * s.d2};
  };
  expect_invalid([&] { check_law_within_reach(o, sine_law, 0.0, 1.0, "sine"); }, "sine.rate");
  expect_invalid([&] { ServoAxis axis(o, CommandedLaw{}); }, "servo.law");
}

TEST(AxisLaw, NegativeAmplitudeAndUnknownAxisAreRejectedNamingTheField) {
  AxisLaw law{-0.1, PeriodicShape{LawShape::one_minus_cos, 1.0, 1, 0.0}};
  expect_invalid([&] { law.validate("rotation"); }, "rotation.amplitude");
  law.amplitude = 0.5;
  law.shape.frequency_hz = 0.0;
  expect_invalid([&] { law.validate("translation"); }, "translation.frequency_hz");
  expect_invalid([] { device_axis_from_name("w", "rotation.axis"); }, "rotation.axis");
  EXPECT_EQ(device_axis_from_name("y"), Eigen::Vector3d::UnitY());
  // The law's command carries its exact derivatives.
  law.shape.frequency_hz = 0.5;
  const AxisCommand c = law.commanded()(0.4);
  const ShapeSample s = law.shape.at(0.4);
  EXPECT_DOUBLE_EQ(c.position, 0.5 * s.value);
  EXPECT_DOUBLE_EQ(c.acceleration, 0.5 * s.d2);
}

TEST(ServoOptions, GainDesignReproducesTheDefaults) {
  const ServoOptions o = default_rotary_servo();
  const GalilPidParams g = design_galil_pid(o, 25.0, 3.0, 6.0);
  EXPECT_NEAR(g.kp, o.controller.kp, 1e-3);
  EXPECT_NEAR(g.kd, o.controller.kd, 0.1);
  EXPECT_NEAR(g.ki, o.controller.ki, 1e-4);
  EXPECT_NEAR(g.acceleration_feedforward_v_s2_per_rad, o.controller.acceleration_feedforward_v_s2_per_rad, 1e-6);
  EXPECT_NEAR(g.velocity_feedforward_v_s_per_rad, o.controller.velocity_feedforward_v_s_per_rad, 1e-9);
}

}  // namespace

namespace {

using namespace hil::rig;

TEST(RigKinematics, CombinedRotationAndTranslationFollowTheAnalyticLawsWithinTheRigFigure) {
  // The rotary table on the linear carriage, both at the paper's maximal laws, against the analytic
  // MotionLawModel of each.
  constexpr double kPi = std::numbers::pi;
  const double angle_rad = 60.0 * kPi / 180.0, travel_m = 0.5;
  const PeriodicShape shape{LawShape::one_minus_cos, 1.0, 1, 0.0};
  auto law = [&](double amplitude) {
    return CommandedLaw([&shape, amplitude](double t) {
      const ShapeSample s = shape.at(t);
      return AxisCommand{amplitude * s.value, amplitude * s.d1, amplitude * s.d2};
    });
  };
  ServoAxis table(default_rotary_servo(), law(angle_rad));
  ServoAxis carriage(default_linear_servo(), law(travel_m));
  hil::v1::MotionLaw rotation;
  rotation.set_kind(hil::v1::MOTION_KIND_ROTATION);
  rotation.set_axis(hil::v1::AXIS_Z);
  rotation.set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  rotation.set_amplitude_rad(angle_rad);
  rotation.set_frequency_hz(1.0);
  rotation.set_periods(1);
  hil::v1::MotionLaw translation = rotation;
  translation.set_kind(hil::v1::MOTION_KIND_TRANSLATION);
  translation.set_axis(hil::v1::AXIS_X);
  translation.set_amplitude_m(travel_m);
  const MotionLawModel rotation_model(rotation, 9.80665), translation_model(translation, 9.80665);
  double worst_angle_deg = 0, worst_position_m = 0;
  for (std::int64_t t_ns = 0; t_ns <= 1'200'000'000; t_ns += 1'000'000) {
    table.advance_to(t_ns);
    carriage.advance_to(t_ns);
    const AxisSample r = table.sample(), x = carriage.sample();
    const Kinematics k = rig_kinematics(RigPlacement{}, &r, 0.0, &x, 0.0);
    const double t = 1e-9 * static_cast<double>(t_ns);
    worst_angle_deg = std::max(worst_angle_deg,
                               k.orientation.angularDistance(rotation_model.at(t).orientation) * 180.0 / kPi);
    worst_position_m = std::max(worst_position_m, (k.position_m - translation_model.at(t).position_m).norm());
    // Specific force is consistent with the pose: |f| = |a − g|.
    EXPECT_NEAR(k.specific_force_m_s2.norm(), (k.acceleration_m_s2 - Eigen::Vector3d(0, 0, -9.80665)).norm(), 1e-9);
  }
  std::printf("combined rotation 60 deg + translation 0.5 m at 1 Hz: max %.4f deg, %.3g m from the analytic laws\n",
              worst_angle_deg, worst_position_m);
  EXPECT_LT(worst_angle_deg, 2e-2);
  EXPECT_LT(worst_position_m, 1e-3);
}

}  // namespace

namespace {

// Both CVODE methods (Adams-Moulton with fixed point; BDF with dense Newton), each restarted at every
// sample, agree with the closed form of a held-input sequence alike.
TEST(ServoPlant, BothIntegrationMethodsMatchTheClosedFormAcrossSampleInstants) {
  for (const SolverMethod method : {SolverMethod::adams, SolverMethod::bdf}) {
    ServoOptions o = linear_ode_options();
    o.solver.method = method;
    ServoPlant plant(o);
    OpenLoopState exact{0.0, 0.0};
    double worst = 0, scale = 0;
    for (int k = 0; k < 2000; ++k) {
      const double current_a = k % 7 < 3 ? 1.5 : -0.5;  // steps at sample instants
      plant.set_amplifier_input_v(current_a / o.amplifier.gain_a_per_v);
      plant.advance_to((k + 1) * 1e-4);
      exact = open_loop(o, current_a, exact, 1e-4);
      scale = std::max(scale, std::abs(exact.omega_rad_s));
      worst = std::max(worst, std::abs(plant.motor_rate_rad_s() - exact.omega_rad_s));
    }
    EXPECT_LT(worst / scale, 1e-9) << (method == SolverMethod::adams ? "adams" : "bdf");
    EXPECT_GT(plant.solver_steps(), 2000);  // counted across the restarts
  }
}

}  // namespace
