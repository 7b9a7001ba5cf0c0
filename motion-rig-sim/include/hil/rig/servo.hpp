// The Galil DMC-1410 bench as a servo: motor and load ODE integrated with SUNDIALS CVODE, a discrete
// PID on quantised encoder counts at the 0.1 ms servo period, zero-order-hold DAC output, a current
// amplifier with saturation. The achieved motion is the rig's truth; the commanded law is only its input.
// docs/motion-rig.md (servo model) gives the equations, the constants' sources and how the gains were set.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "hil/rig/motion_law.hpp"
#include "hil/rig/shapes.hpp"

namespace hil::rig {

// Motor constants: paper II.C (Kt, J, R); back-EMF constant equals Kt in SI units.
struct MotorParams {
  double kt_nm_per_a = 0.1;
  double rotor_inertia_kg_m2 = 2e-4;
  double resistance_ohm = 2.0;
  double ke_v_s_per_rad = 0.1;
};

// Current amplifier (AMP-1460 class): i = Ka·u, limited to ±current_limit_a and to what the supply can
// drive through R against the back-EMF: |R·i + Ke·ω| <= supply_v.
struct AmplifierParams {
  double gain_a_per_v = 4.0;     // paper II.C
  double supply_v = 12.0;        // paper II.C (±12 V)
  double current_limit_a = 6.0;  // assumption: the stall current supply_v / R
};

// Friction at the motor shaft: viscous b·ω plus Coulomb Tc·tanh(ω/ω_s) (smoothed so the ODE stays C¹).
struct FrictionParams {
  double viscous_nm_s_per_rad = 1e-5;
  double coulomb_nm = 2e-3;
  double coulomb_smoothing_rad_s = 1e-2;
};

enum class AxisKind { rotary, linear };

// What the motor drives. Rotary: the output turns 1/gear_ratio rad per motor rad and carries
// payload_inertia_kg_m2. Linear: the output moves drive_ratio_m_per_rad per motor rad and carries
// payload_mass_kg. The payload is reflected to the motor as J·(1/N)² or m·r².
struct TransmissionParams {
  AxisKind kind = AxisKind::rotary;
  double gear_ratio = 20.0;               // assumption: see docs (encoder resolution vs 2e-2 deg)
  double payload_inertia_kg_m2 = 1e-3;    // unit + fixture plate on the output
  double drive_ratio_m_per_rad = 0.03;    // linear: belt pulley of 30 mm radius
  double payload_mass_kg = 1.0;           // linear: carriage + unit
};

struct EncoderParams {
  double counts_per_rev = 1000.0;  // paper II.C, on the motor shaft
};

// The Galil digital filter on the position error e (encoder counts), in DAC counts:
//   D_k = 4·KP·e_k + 4·KD·(e_k − e_{k−1}) + (KI/2)·Σ e_j,
// optionally low-passed y_k = PL·y_{k−1} + (1 − PL)·D_k, then u = y·dac_v_per_count clamped to
// ±command_limit_v and held over the sample (zero-order hold). Defaults: docs/motion-rig.md (gains).
struct GalilPidParams {
  // The rotary table's gains: design_galil_pid(default rotary, 25 Hz, lead 3, integral 6), rounded.
  double kp = 20.332;
  double kd = 3883.1;
  double ki = 0.4258;
  double pl = 0.9;                            // low-pass pole in [0, 1); 0 = off
  // Galil FV / FA in SI at the motor: u += FV·ω_cmd + FA·α_cmd (the commanded law's own derivatives);
  // the defaults are the nominal b/(Kt·Ka) and J/(Kt·Ka) of the rotary table.
  double velocity_feedforward_v_s_per_rad = 2.5e-5;
  double acceleration_feedforward_v_s2_per_rad = 5.0625e-4;
  double integrator_limit_v = 2.0;            // anti-windup: |(KI/2)Σe|·dac_v_per_count <= this
  double dac_v_per_count = 20.0 / 65536.0;    // 16-bit DAC over ±10 V
  double command_limit_v = 10.0;              // ±10 V motor command
  std::int64_t sample_period_ns = 100'000;    // paper II.C: 0.1 ms
  bool quantise_dac = true;
};

// How the plant is integrated between controller samples. `exact` (the default): the plant is affine
// in ω between the amplifier's kinks and outside the Coulomb smoothing band, so each piece is
// propagated in closed form and switched at the kink, with small Runge-Kutta steps inside the band
// only (docs/motion-rig.md: integration gives its agreement with CVODE). `adams` and `bdf` are SUNDIALS
// CVODE, restarted at every controller sample: Adams-Moulton with fixed-point iteration (the plant is
// not stiff: its fastest rate, the smoothed Coulomb slope Tc/(ω_s·J), is about 1e3 1/s against the
// 0.1 ms interval), and BDF with a dense direct solver; the tolerances below apply to these two.
enum class SolverMethod { exact, adams, bdf };
struct SolverOptions {
  SolverMethod method = SolverMethod::exact;
  double relative_tolerance = 1e-10;
  double absolute_tolerance_rad = 1e-12;
  double absolute_tolerance_rad_s = 1e-10;
  long max_steps_per_call = 10'000;
};

// "exact", "adams" or "bdf".
const char* solver_method_name(SolverMethod method);

struct ServoOptions {
  MotorParams motor;
  AmplifierParams amplifier;
  FrictionParams friction;
  TransmissionParams transmission;
  EncoderParams encoder;
  GalilPidParams controller;
  SolverOptions solver;
};

// The rotary table and the linear axis with the defaults above.
ServoOptions default_rotary_servo();
ServoOptions default_linear_servo();

// Gains from a loop-shaping rule on the plant K/s² (DAC counts to encoder counts): crossover at
// crossover_hz, PD zero at wc/lead_ratio, integral zero at wc/integral_ratio (docs: how the gains were set).
// With feedforward, FV and FA are set from the nominal model (b/(Kt·Ka), J/(Kt·Ka)), otherwise zero.
// Returns options.controller with KP, KD, KI, FV, FA replaced.
GalilPidParams design_galil_pid(const ServoOptions& options, double crossover_hz, double lead_ratio = 3.0,
                                double integral_ratio = 6.0, bool feedforward = true);

// Throws std::invalid_argument naming the field, e.g. "servo.motor.kt_nm_per_a: must be > 0".
void validate(const ServoOptions& options);

// Output units per motor radian: 1/gear_ratio (rad/rad) or drive_ratio_m_per_rad (m/rad).
double output_per_motor_rad(const ServoOptions& options);
// Motor rotor plus the reflected payload.
double total_inertia_kg_m2(const ServoOptions& options);

// The motor and load ODE with the amplifier input held (y = [motor angle rad, motor rate rad/s]):
//   J dω/dt = Kt·i(u, ω) − b·ω − Tc·tanh(ω/ω_s),   dθ/dt = ω,
// integrated by options.solver.method. With CVODE, every change of the held input restarts it
// (CVodeReInit): the input is discontinuous there.
class ServoPlant {
 public:
  explicit ServoPlant(const ServoOptions& options, double motor_angle_rad = 0.0, double motor_rate_rad_s = 0.0,
                      double t_s = 0.0);
  ~ServoPlant();
  ServoPlant(ServoPlant&&) noexcept;
  ServoPlant& operator=(ServoPlant&&) noexcept;

  void set_amplifier_input_v(double u_v);
  // Integrates to t_s exactly (a stop time at t_s: no step crosses it). t_s >= time_s().
  void advance_to(double t_s);

  double time_s() const;
  double motor_angle_rad() const;
  double motor_rate_rad_s() const;
  double motor_acceleration_rad_s2() const;  // the ODE's right-hand side at the current state
  double motor_current_a() const;
  double amplifier_input_v() const;
  // CVODE steps taken so far; with the exact method, the pieces (closed-form segments and Runge-Kutta
  // steps in the friction band) the intervals were split into.
  long solver_steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The commanded law of the output (rad or m) and its derivatives at time t_s.
struct AxisCommand {
  double position = 0, rate = 0, acceleration = 0;
};
using CommandedLaw = std::function<AxisCommand(double t_s)>;

// A bench law for one axis: amplitude (rad or m) times a shape in time.
struct AxisLaw {
  double amplitude = 0.0;
  PeriodicShape shape;

  // Throws std::invalid_argument naming the field ("<prefix>.amplitude: must be >= 0", ...).
  void validate(std::string_view prefix = "law") const;
  AxisCommand at(double t_s) const;
  CommandedLaw commanded() const;  // a copy of this law as the servo's input
};

// The axis' achieved motion at one instant, in output units (rad, rad/s, rad/s² or m, m/s, m/s²).
struct AxisSample {
  std::int64_t t_ns = 0;
  double position = 0, rate = 0, acceleration = 0;
  double commanded_position = 0;
  double motor_current_a = 0;
  double command_v = 0;
};

// What the axis can deliver, in output units: the no-load speed at the supply and the acceleration at
// the current limit with no friction.
struct ServoReach {
  double max_rate = 0;
  double max_acceleration = 0;
};
ServoReach servo_reach(const ServoOptions& options);

// Samples the law every 1 ms over [t0_s, t1_s] and rejects it (std::invalid_argument naming field +
// ".rate" or field + ".acceleration") when the current or the voltage it needs exceeds the amplifier's
// limits (steady-state demand J·α + b·ω + Tc, and R·i + Ke·ω against the supply).
void check_law_within_reach(const ServoOptions& options, const CommandedLaw& law, double t0_s, double t1_s,
                            const std::string& field = "law");

// A servo axis tracking a commanded law. Starts at rest at the law's position at t = 0 (the encoder
// reads count 0 there), the controller's first sample at t = 0.
class ServoAxis {
 public:
  ServoAxis(const ServoOptions& options, CommandedLaw law);

  // Runs the controller and the plant up to t_ns (controller samples at multiples of the period).
  void advance_to(std::int64_t t_ns);
  AxisSample sample() const;
  // Achieved motion at each requested time (non-decreasing, >= the current time).
  std::vector<AxisSample> track(std::span<const std::int64_t> times_ns);
  // Every step_ns from the current time to t_end_ns inclusive.
  std::vector<AxisSample> track_until(std::int64_t t_end_ns, std::int64_t step_ns);

  std::int64_t time_ns() const { return time_ns_; }
  std::int64_t position_error_counts() const { return last_error_counts_; }
  const ServoOptions& options() const { return options_; }
  long solver_steps() const { return plant_.solver_steps(); }

 private:
  void run_controller_sample(std::int64_t t_ns);

  ServoOptions options_;
  CommandedLaw law_;
  ServoPlant plant_;
  double output_per_motor_rad_;
  double counts_per_motor_rad_;
  double motor_zero_rad_;  // motor angle of output position 0 at count 0
  std::int64_t time_ns_ = 0;
  std::int64_t next_sample_ns_ = 0;
  std::int64_t last_error_counts_ = 0;
  double error_sum_counts_ = 0;
  double filter_state_dac_ = 0;
  double last_command_position_ = 0;
};

// How the axes carry the unit: the rotary table rides on the linear carriage. The rotation is about a
// device axis; the translation is along the world direction that a device axis had at the start.
struct RigPlacement {
  Eigen::Quaterniond initial_orientation = Eigen::Quaterniond::Identity();  // device -> world
  Eigen::Vector3d initial_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_axis_device = Eigen::Vector3d::UnitZ();     // unit
  Eigen::Vector3d translation_axis_device = Eigen::Vector3d::UnitX();  // unit
  double gravity_m_s2 = 9.80665;
};

// The unit's truth from the achieved motion of either axis or both (nullptr: that axis is still at its
// start). Positions are taken relative to the axis' start position (rad or m).
Kinematics rig_kinematics(const RigPlacement& placement, const AxisSample* rotation, double rotation_start_rad,
                          const AxisSample* translation, double translation_start_m);

}  // namespace hil::rig
