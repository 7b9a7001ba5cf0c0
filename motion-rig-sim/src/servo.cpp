#include "hil/rig/servo.hpp"

#include "servo_exact.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace hil::rig {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// One check for every SUNDIALS return code: negative codes are failures, named with the call.
void check_sundials(int code, const char* call, const std::string& last_message = {}) {
  if (code < 0) {
    std::string what = std::string("servo: SUNDIALS ") + call + " failed with code " + std::to_string(code);
    if (!last_message.empty()) what += ": " + last_message;
    throw std::runtime_error(what);
  }
}
template <typename T>
T* check_created(T* p, const char* call) {
  if (p == nullptr) throw std::runtime_error(std::string("servo: SUNDIALS ") + call + " returned null");
  return p;
}

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct NonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver nls) const { SUNNonlinSolFree(nls); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using NonlinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

void require(bool ok, const std::string& field, const char* rule) {
  if (!ok) throw std::invalid_argument("servo." + field + ": " + rule);
}
bool positive(double x) { return x > 0.0 && std::isfinite(x); }
bool non_negative(double x) { return x >= 0.0 && std::isfinite(x); }

double amplifier_current_limit_a(const ServoOptions& o) {
  return std::min({o.amplifier.current_limit_a, o.amplifier.gain_a_per_v * o.controller.command_limit_v,
                   o.amplifier.supply_v / o.motor.resistance_ohm});
}

}  // namespace

const char* solver_method_name(SolverMethod method) {
  switch (method) {
    case SolverMethod::exact: return "exact";
    case SolverMethod::adams: return "adams";
    case SolverMethod::bdf: return "bdf";
  }
  return "unknown";
}

ServoOptions default_rotary_servo() { return ServoOptions{}; }

ServoOptions default_linear_servo() {
  ServoOptions o;
  o.transmission.kind = AxisKind::linear;
  // Nine times the rotary inertia at the motor asks for nine times the gains at the same crossover; the
  // derivative kick of a one-count step then grows likewise, so the crossover is lower and PL stronger.
  o.controller.pl = 0.95;
  o.controller = design_galil_pid(o, 15.0, 3.0, 6.0);
  return o;
}

void validate(const ServoOptions& o) {
  require(positive(o.motor.kt_nm_per_a), "motor.kt_nm_per_a", "must be > 0");
  require(positive(o.motor.rotor_inertia_kg_m2), "motor.rotor_inertia_kg_m2", "must be > 0");
  require(positive(o.motor.resistance_ohm), "motor.resistance_ohm", "must be > 0");
  require(non_negative(o.motor.ke_v_s_per_rad), "motor.ke_v_s_per_rad", "must be >= 0");
  require(positive(o.amplifier.gain_a_per_v), "amplifier.gain_a_per_v", "must be > 0");
  require(positive(o.amplifier.supply_v), "amplifier.supply_v", "must be > 0");
  require(positive(o.amplifier.current_limit_a), "amplifier.current_limit_a", "must be > 0");
  require(non_negative(o.friction.viscous_nm_s_per_rad), "friction.viscous_nm_s_per_rad", "must be >= 0");
  require(non_negative(o.friction.coulomb_nm), "friction.coulomb_nm", "must be >= 0");
  require(positive(o.friction.coulomb_smoothing_rad_s), "friction.coulomb_smoothing_rad_s", "must be > 0");
  if (o.transmission.kind == AxisKind::rotary) {
    require(positive(o.transmission.gear_ratio), "transmission.gear_ratio", "must be > 0");
    require(non_negative(o.transmission.payload_inertia_kg_m2), "transmission.payload_inertia_kg_m2",
            "must be >= 0");
  } else if (o.transmission.kind == AxisKind::linear) {
    require(positive(o.transmission.drive_ratio_m_per_rad), "transmission.drive_ratio_m_per_rad", "must be > 0");
    require(non_negative(o.transmission.payload_mass_kg), "transmission.payload_mass_kg", "must be >= 0");
  } else {
    require(false, "transmission.kind", "must be rotary or linear");
  }
  require(positive(o.encoder.counts_per_rev), "encoder.counts_per_rev", "must be > 0");
  require(non_negative(o.controller.kp), "controller.kp", "must be >= 0");
  require(non_negative(o.controller.kd), "controller.kd", "must be >= 0");
  require(non_negative(o.controller.ki), "controller.ki", "must be >= 0");
  require(o.controller.pl >= 0.0 && o.controller.pl < 1.0, "controller.pl", "must be in [0, 1)");
  require(std::isfinite(o.controller.velocity_feedforward_v_s_per_rad), "controller.velocity_feedforward_v_s_per_rad",
          "must be finite");
  require(std::isfinite(o.controller.acceleration_feedforward_v_s2_per_rad),
          "controller.acceleration_feedforward_v_s2_per_rad", "must be finite");
  require(non_negative(o.controller.integrator_limit_v), "controller.integrator_limit_v", "must be >= 0");
  require(positive(o.controller.dac_v_per_count), "controller.dac_v_per_count", "must be > 0");
  require(positive(o.controller.command_limit_v), "controller.command_limit_v", "must be > 0");
  require(o.controller.sample_period_ns > 0, "controller.sample_period_ns", "must be > 0");
  require(o.solver.method == SolverMethod::exact || o.solver.method == SolverMethod::adams ||
              o.solver.method == SolverMethod::bdf,
          "solver.method", "must be exact, adams or bdf");
  require(positive(o.solver.relative_tolerance), "solver.relative_tolerance", "must be > 0");
  require(positive(o.solver.absolute_tolerance_rad), "solver.absolute_tolerance_rad", "must be > 0");
  require(positive(o.solver.absolute_tolerance_rad_s), "solver.absolute_tolerance_rad_s", "must be > 0");
  require(o.solver.max_steps_per_call > 0, "solver.max_steps_per_call", "must be > 0");
}

double output_per_motor_rad(const ServoOptions& o) {
  return o.transmission.kind == AxisKind::rotary ? 1.0 / o.transmission.gear_ratio
                                                 : o.transmission.drive_ratio_m_per_rad;
}

double total_inertia_kg_m2(const ServoOptions& o) {
  const double k = output_per_motor_rad(o);
  const double payload = o.transmission.kind == AxisKind::rotary ? o.transmission.payload_inertia_kg_m2
                                                                 : o.transmission.payload_mass_kg;
  return o.motor.rotor_inertia_kg_m2 + payload * k * k;
}

GalilPidParams design_galil_pid(const ServoOptions& o, double crossover_hz, double lead_ratio,
                                double integral_ratio, bool feedforward) {
  require(positive(crossover_hz), "controller.crossover_hz", "must be > 0");
  require(lead_ratio > 1.0 && std::isfinite(lead_ratio), "controller.lead_ratio", "must be > 1");
  require(integral_ratio > 1.0 && std::isfinite(integral_ratio), "controller.integral_ratio", "must be > 1");
  GalilPidParams g = o.controller;
  const double t_s = static_cast<double>(g.sample_period_ns) * 1e-9;
  // Plant from DAC counts to encoder counts: K/s², K = dac·Ka·Kt/J·(counts per rad).
  const double k = g.dac_v_per_count * o.amplifier.gain_a_per_v * o.motor.kt_nm_per_a / total_inertia_kg_m2(o) *
                   o.encoder.counts_per_rev / kTwoPi;
  const double wc = kTwoPi * crossover_hz;
  // C(s) = D·(s + wc/lead) + I/s with |C P|(wc) = 1, neglecting the integral term there.
  const double d = wc / (k * std::sqrt(1.0 + 1.0 / (lead_ratio * lead_ratio)));
  const double p = d * wc / lead_ratio;
  const double i = p * wc / integral_ratio;
  // Galil equivalents: P = 4·KP, D = 4·T·KD, I = KI / (2T).
  g.kp = p / 4.0;
  g.kd = d / (4.0 * t_s);
  g.ki = 2.0 * t_s * i;
  const double ka_kt = o.amplifier.gain_a_per_v * o.motor.kt_nm_per_a;
  g.velocity_feedforward_v_s_per_rad = feedforward ? o.friction.viscous_nm_s_per_rad / ka_kt : 0.0;
  g.acceleration_feedforward_v_s2_per_rad = feedforward ? total_inertia_kg_m2(o) / ka_kt : 0.0;
  return g;
}

// ---------------------------------------------------------------------------------------------------
struct ServoPlant::Impl {
  ServoOptions o;
  detail::ServoDynamics dynamics;
  bool exact = false;
  double u_v = 0;
  double t_s = 0;
  detail::PlantState state;   // the exact method's state
  long exact_pieces = 0;
  std::string last_message;
  ContextPtr ctx;
  VectorPtr y;
  MatrixPtr a;
  LinearSolverPtr ls;
  NonlinearSolverPtr nls;
  long steps_before_restart = 0;  // CVodeReInit zeroes CVODE's own step counter
  CvodePtr mem;

  double commanded_current_a() const { return o.amplifier.gain_a_per_v * u_v; }
  double current_a(double omega) const { return dynamics.current_a(commanded_current_a(), omega); }
  double acceleration(double omega) const { return dynamics.acceleration(commanded_current_a(), omega); }
  double theta() const { return exact ? state.theta_rad : N_VGetArrayPointer(y.get())[0]; }
  double omega() const { return exact ? state.omega_rad_s : N_VGetArrayPointer(y.get())[1]; }
  static int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user_data) {
    const auto* self = static_cast<const Impl*>(user_data);
    const sunrealtype* yv = N_VGetArrayPointer(y);
    sunrealtype* dv = N_VGetArrayPointer(ydot);
    dv[0] = yv[1];
    dv[1] = self->acceleration(yv[1]);
    return 0;
  }
  static void on_error(int, const char* module, const char* function, char* msg, void* user_data) {
    static_cast<Impl*>(user_data)->last_message = std::string(module) + "." + function + ": " + msg;
  }
  void check(int code, const char* call) { check_sundials(code, call, last_message); }
};

ServoPlant::ServoPlant(const ServoOptions& options, double motor_angle_rad, double motor_rate_rad_s, double t_s)
    : impl_(std::make_unique<Impl>()) {
  validate(options);
  Impl& m = *impl_;
  m.o = options;
  m.dynamics = detail::ServoDynamics::of(options);
  m.t_s = t_s;
  if (options.solver.method == SolverMethod::exact) {
    m.exact = true;
    m.state = {motor_angle_rad, motor_rate_rad_s};
    return;
  }
  SUNContext ctx = nullptr;
  check_sundials(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  m.ctx.reset(ctx);
  m.y.reset(check_created(N_VNew_Serial(2, ctx), "N_VNew_Serial"));
  N_VGetArrayPointer(m.y.get())[0] = motor_angle_rad;
  N_VGetArrayPointer(m.y.get())[1] = motor_rate_rad_s;
  const bool adams = options.solver.method == SolverMethod::adams;
  m.mem.reset(check_created(CVodeCreate(adams ? CV_ADAMS : CV_BDF, ctx), "CVodeCreate"));
  void* mem = m.mem.get();
  m.check(CVodeSetErrHandlerFn(mem, &Impl::on_error, &m), "CVodeSetErrHandlerFn");
  m.check(CVodeInit(mem, &Impl::rhs, t_s, m.y.get()), "CVodeInit");
  m.check(CVodeSetUserData(mem, &m), "CVodeSetUserData");
  VectorPtr abstol(check_created(N_VNew_Serial(2, ctx), "N_VNew_Serial"));
  N_VGetArrayPointer(abstol.get())[0] = options.solver.absolute_tolerance_rad;
  N_VGetArrayPointer(abstol.get())[1] = options.solver.absolute_tolerance_rad_s;
  m.check(CVodeSVtolerances(mem, options.solver.relative_tolerance, abstol.get()), "CVodeSVtolerances");
  if (adams) {
    // Non-stiff: fixed-point iteration, no Jacobian and no linear solve per step.
    m.nls.reset(check_created(SUNNonlinSol_FixedPoint(m.y.get(), 0, ctx), "SUNNonlinSol_FixedPoint"));
    m.check(CVodeSetNonlinearSolver(mem, m.nls.get()), "CVodeSetNonlinearSolver");
  } else {
    m.a.reset(check_created(SUNDenseMatrix(2, 2, ctx), "SUNDenseMatrix"));
    m.ls.reset(check_created(SUNLinSol_Dense(m.y.get(), m.a.get(), ctx), "SUNLinSol_Dense"));
    m.check(CVodeSetLinearSolver(mem, m.ls.get(), m.a.get()), "CVodeSetLinearSolver");
  }
  m.check(CVodeSetMaxNumSteps(mem, options.solver.max_steps_per_call), "CVodeSetMaxNumSteps");
}

ServoPlant::~ServoPlant() = default;
ServoPlant::ServoPlant(ServoPlant&&) noexcept = default;
ServoPlant& ServoPlant::operator=(ServoPlant&&) noexcept = default;

void ServoPlant::set_amplifier_input_v(double u_v) {
  Impl& m = *impl_;
  if (u_v == m.u_v) return;
  m.u_v = u_v;
  if (m.exact) return;  // nothing carried across the step: each interval starts from the state alone
  // The input steps here: restart the multistep history instead of integrating across the jump.
  long n = 0;
  m.check(CVodeGetNumSteps(m.mem.get(), &n), "CVodeGetNumSteps");
  m.steps_before_restart += n;
  m.check(CVodeReInit(m.mem.get(), m.t_s, m.y.get()), "CVodeReInit");
}

void ServoPlant::advance_to(double t_s) {
  Impl& m = *impl_;
  if (!(t_s >= m.t_s)) throw std::invalid_argument("servo.advance_to: time must not go backwards");
  if (t_s == m.t_s) return;
  if (m.exact) {
    m.exact_pieces += detail::propagate_exactly(m.dynamics, m.commanded_current_a(), t_s - m.t_s, m.state);
    m.t_s = t_s;
    return;
  }
  m.check(CVodeSetStopTime(m.mem.get(), t_s), "CVodeSetStopTime");
  sunrealtype t_reached = m.t_s;
  m.check(CVode(m.mem.get(), t_s, m.y.get(), &t_reached, CV_NORMAL), "CVode");
  m.t_s = t_s;
}

double ServoPlant::time_s() const { return impl_->t_s; }
double ServoPlant::motor_angle_rad() const { return impl_->theta(); }
double ServoPlant::motor_rate_rad_s() const { return impl_->omega(); }
double ServoPlant::motor_acceleration_rad_s2() const { return impl_->acceleration(motor_rate_rad_s()); }
double ServoPlant::motor_current_a() const { return impl_->current_a(motor_rate_rad_s()); }
double ServoPlant::amplifier_input_v() const { return impl_->u_v; }
long ServoPlant::solver_steps() const {
  if (impl_->exact) return impl_->exact_pieces;
  long n = 0;
  check_sundials(CVodeGetNumSteps(impl_->mem.get(), &n), "CVodeGetNumSteps");
  return impl_->steps_before_restart + n;
}

// ---------------------------------------------------------------------------------------------------
void AxisLaw::validate(std::string_view prefix) const {
  if (!(amplitude >= 0.0) || !std::isfinite(amplitude)) {
    throw std::invalid_argument(std::string(prefix) + ".amplitude: must be >= 0 and finite");
  }
  shape.validate(prefix);
}

AxisCommand AxisLaw::at(double t_s) const {
  const ShapeSample s = shape.at(t_s);
  return {amplitude * s.value, amplitude * s.d1, amplitude * s.d2};
}

CommandedLaw AxisLaw::commanded() const {
  return [law = *this](double t_s) { return law.at(t_s); };
}

ServoReach servo_reach(const ServoOptions& o) {
  validate(o);
  const double k = output_per_motor_rad(o);
  ServoReach r;
  r.max_rate = o.motor.ke_v_s_per_rad > 0.0 ? k * o.amplifier.supply_v / o.motor.ke_v_s_per_rad
                                            : std::numeric_limits<double>::infinity();
  r.max_acceleration = k * o.motor.kt_nm_per_a * amplifier_current_limit_a(o) / total_inertia_kg_m2(o);
  return r;
}

void check_law_within_reach(const ServoOptions& o, const CommandedLaw& law, double t0_s, double t1_s,
                            const std::string& field) {
  validate(o);
  const double k = output_per_motor_rad(o);
  const double j = total_inertia_kg_m2(o);
  const double i_max = amplifier_current_limit_a(o);
  const ServoReach reach = servo_reach(o);
  const auto& f = o.friction;
  const int n = std::max(1, static_cast<int>(std::ceil((t1_s - t0_s) / 1e-3)));
  for (int s = 0; s <= n; ++s) {
    const double t = t0_s + (t1_s - t0_s) * s / n;
    const AxisCommand c = law(t);
    const double w = c.rate / k, alpha = c.acceleration / k;
    const double i = (j * alpha + f.viscous_nm_s_per_rad * w + f.coulomb_nm * std::tanh(w / f.coulomb_smoothing_rad_s)) /
                     o.motor.kt_nm_per_a;
    const double v = o.motor.resistance_ohm * i + o.motor.ke_v_s_per_rad * w;
    std::ostringstream msg;
    msg << field;
    if (std::abs(c.rate) > reach.max_rate) {
      msg << ".rate: " << std::abs(c.rate) << " at t = " << t << " s exceeds the servo's reach " << reach.max_rate
          << " (back-EMF at the " << o.amplifier.supply_v << " V supply)";
      throw std::invalid_argument(msg.str());
    }
    if (std::abs(i) > i_max) {
      msg << ".acceleration: " << std::abs(c.acceleration) << " at t = " << t << " s needs " << std::abs(i)
          << " A, beyond the amplifier's " << i_max << " A (reach " << reach.max_acceleration << ")";
      throw std::invalid_argument(msg.str());
    }
    if (std::abs(v) > o.amplifier.supply_v) {
      msg << ".rate: " << std::abs(c.rate) << " with acceleration " << std::abs(c.acceleration) << " at t = " << t
          << " s needs " << std::abs(v) << " V, beyond the " << o.amplifier.supply_v << " V supply";
      throw std::invalid_argument(msg.str());
    }
  }
}

// ---------------------------------------------------------------------------------------------------
ServoAxis::ServoAxis(const ServoOptions& options, CommandedLaw law)
    : options_(options),
      law_(std::move(law)),
      // Start at rest at the law's start position, aligned with the centre of encoder count 0.
      plant_(options, law_ ? law_(0.0).position / output_per_motor_rad(options) : 0.0, 0.0, 0.0),
      output_per_motor_rad_(output_per_motor_rad(options)),
      counts_per_motor_rad_(options.encoder.counts_per_rev / kTwoPi) {
  if (!law_) throw std::invalid_argument("servo.law: must be set");
  motor_zero_rad_ = plant_.motor_angle_rad();
  last_command_position_ = law_(0.0).position;
  run_controller_sample(0);
  next_sample_ns_ = options_.controller.sample_period_ns;
}

void ServoAxis::run_controller_sample(std::int64_t t_ns) {
  const GalilPidParams& g = options_.controller;
  const AxisCommand c = law_(static_cast<double>(t_ns) * 1e-9);
  last_command_position_ = c.position;
  // Encoder and profiler in integer counts, relative to the start position.
  const auto measured = std::llround((plant_.motor_angle_rad() - motor_zero_rad_) * counts_per_motor_rad_);
  const auto commanded = std::llround((c.position / output_per_motor_rad_ - motor_zero_rad_) * counts_per_motor_rad_);
  const std::int64_t e = commanded - measured;
  // Anti-windup: the integral term is held within ±integrator_limit_v.
  error_sum_counts_ += static_cast<double>(e);
  if (g.ki > 0.0) {
    const double sum_limit = g.integrator_limit_v / g.dac_v_per_count / (0.5 * g.ki);
    error_sum_counts_ = std::clamp(error_sum_counts_, -sum_limit, sum_limit);
  }
  const double d_dac = 4.0 * g.kp * static_cast<double>(e) + 4.0 * g.kd * static_cast<double>(e - last_error_counts_) +
                       0.5 * g.ki * error_sum_counts_;
  last_error_counts_ = e;
  filter_state_dac_ = g.pl * filter_state_dac_ + (1.0 - g.pl) * d_dac;
  const double dac_counts = g.quantise_dac ? std::nearbyint(filter_state_dac_) : filter_state_dac_;
  // Feedforward from the law's own rate and acceleration, at the motor.
  const double feedforward_v = g.velocity_feedforward_v_s_per_rad * c.rate / output_per_motor_rad_ +
                               g.acceleration_feedforward_v_s2_per_rad * c.acceleration / output_per_motor_rad_;
  const double u =
      std::clamp(dac_counts * g.dac_v_per_count + feedforward_v, -g.command_limit_v, g.command_limit_v);
  plant_.set_amplifier_input_v(u);
}

void ServoAxis::advance_to(std::int64_t t_ns) {
  if (t_ns < time_ns_) throw std::invalid_argument("servo.advance_to: time must not go backwards");
  while (next_sample_ns_ <= t_ns) {
    plant_.advance_to(static_cast<double>(next_sample_ns_) * 1e-9);
    run_controller_sample(next_sample_ns_);
    next_sample_ns_ += options_.controller.sample_period_ns;
  }
  plant_.advance_to(static_cast<double>(t_ns) * 1e-9);
  time_ns_ = t_ns;
}

AxisSample ServoAxis::sample() const {
  AxisSample s;
  s.t_ns = time_ns_;
  s.position = plant_.motor_angle_rad() * output_per_motor_rad_;
  s.rate = plant_.motor_rate_rad_s() * output_per_motor_rad_;
  s.acceleration = plant_.motor_acceleration_rad_s2() * output_per_motor_rad_;
  s.commanded_position = law_(static_cast<double>(time_ns_) * 1e-9).position;
  s.motor_current_a = plant_.motor_current_a();
  s.command_v = plant_.amplifier_input_v();
  return s;
}

std::vector<AxisSample> ServoAxis::track(std::span<const std::int64_t> times_ns) {
  std::vector<AxisSample> out;
  out.reserve(times_ns.size());
  for (const std::int64_t t : times_ns) {
    advance_to(t);
    out.push_back(sample());
  }
  return out;
}

std::vector<AxisSample> ServoAxis::track_until(std::int64_t t_end_ns, std::int64_t step_ns) {
  if (step_ns <= 0) throw std::invalid_argument("servo.track_until.step_ns: must be > 0");
  std::vector<AxisSample> out;
  for (std::int64_t t = time_ns_; t <= t_end_ns; t += step_ns) {
    advance_to(t);
    out.push_back(sample());
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------
Kinematics rig_kinematics(const RigPlacement& placement, const AxisSample* rotation, double rotation_start_rad,
                          const AxisSample* translation, double translation_start_m) {
  if (!(placement.gravity_m_s2 >= 0.0)) throw std::invalid_argument("rig.gravity_m_s2: must be >= 0");
  const Eigen::Quaterniond q0 = placement.initial_orientation.normalized();
  Kinematics k;
  k.position_m = placement.initial_position_m;
  k.velocity_m_s.setZero();
  k.acceleration_m_s2.setZero();
  k.angular_velocity_rad_s.setZero();
  k.angular_acceleration_rad_s2.setZero();
  k.orientation = q0;
  if (rotation != nullptr) {
    const Eigen::Vector3d n = placement.rotation_axis_device.normalized();
    k.orientation = (q0 * Eigen::Quaterniond(Eigen::AngleAxisd(rotation->position - rotation_start_rad, n))).normalized();
    // About a device-fixed axis: ω and α in the device frame lie along it.
    k.angular_velocity_rad_s = rotation->rate * n;
    k.angular_acceleration_rad_s2 = rotation->acceleration * n;
  }
  if (translation != nullptr) {
    const Eigen::Vector3d d = q0 * placement.translation_axis_device.normalized();
    k.position_m += (translation->position - translation_start_m) * d;
    k.velocity_m_s = translation->rate * d;
    k.acceleration_m_s2 = translation->acceleration * d;
  }
  const Eigen::Vector3d gravity(0.0, 0.0, -placement.gravity_m_s2);
  k.specific_force_m_s2 = specific_force(k.orientation, k.acceleration_m_s2, gravity);
  return k;
}

}  // namespace hil::rig
