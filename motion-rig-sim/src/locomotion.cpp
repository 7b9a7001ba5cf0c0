#include "hil/rig/locomotion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "hil/device/rng.hpp"
#include "hil/rig/shapes.hpp"

namespace hil::rig {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// Minimum-jerk rise of `amount` over [t0, t1] (s).
ShapeSample rise(double amount, double t0, double t1, double t) {
  const double d = t1 - t0;
  const ShapeSample m = minimum_jerk_rise((t - t0) / d);
  return {amount * m.value, amount * m.d1 / d, amount * m.d2 / (d * d)};
}
// Up to `peak` over [t0, tp], back to zero over [tp, t1], each half minimum-jerk.
ShapeSample bump(double peak, double t0, double tp, double t1, double t) {
  if (t < tp) return rise(peak, t0, tp, t);
  const ShapeSample r = rise(peak, tp, t1, t);
  return {peak - r.value, -r.d1, -r.d2};
}
ShapeSample add(ShapeSample a, ShapeSample b) { return {a.value + b.value, a.d1 + b.d1, a.d2 + b.d2}; }
}  // namespace

std::string_view locomotion_task_name(LocomotionTask task) {
  switch (task) {
    case LocomotionTask::sit_to_stand: return "sit_to_stand";
    case LocomotionTask::stand_to_sit: return "stand_to_sit";
    case LocomotionTask::gait_initiation: return "gait_initiation";
  }
  return "unknown";
}

LocomotionTask locomotion_task_from_name(std::string_view name, std::string_view field) {
  if (name == "sit_to_stand") return LocomotionTask::sit_to_stand;
  if (name == "stand_to_sit") return LocomotionTask::stand_to_sit;
  if (name == "gait_initiation") return LocomotionTask::gait_initiation;
  throw std::invalid_argument(std::string(field) + ": unknown task '" + std::string(name) +
                              "' (sit_to_stand, stand_to_sit, gait_initiation)");
}

LocomotionRanges locomotion_ranges(LocomotionTask task) {
  // docs/motion-rig.md (locomotion) gives the reason for each number.
  LocomotionRanges r;
  switch (task) {
    case LocomotionTask::sit_to_stand:
      r.duration_s = {1.2, 0.9, 2.0, 0.15};
      r.peak_pitch_rad = {35 * kDeg, 20 * kDeg, 50 * kDeg, 5 * kDeg};
      r.peak_pitch_fraction = {0.40, 0.30, 0.50, 0.04};
      r.anteroposterior_m = {0.20, 0.10, 0.30, 0.03};
      r.vertical_m = {0.40, 0.30, 0.50, 0.03};
      r.vertical_onset_fraction = {0.35, 0.25, 0.45, 0.03};
      break;
    case LocomotionTask::stand_to_sit:
      r.duration_s = {1.5, 1.0, 2.5, 0.2};
      r.peak_pitch_rad = {30 * kDeg, 15 * kDeg, 45 * kDeg, 5 * kDeg};
      r.peak_pitch_fraction = {0.60, 0.50, 0.70, 0.04};
      r.anteroposterior_m = {0.20, 0.10, 0.30, 0.03};
      r.vertical_m = {0.40, 0.30, 0.50, 0.03};
      r.vertical_onset_fraction = {0.35, 0.25, 0.45, 0.03};
      break;
    case LocomotionTask::gait_initiation:
      r.duration_s = {2.0, 1.5, 3.0, 0.2};
      r.peak_pitch_rad = {4 * kDeg, 1 * kDeg, 8 * kDeg, 1.5 * kDeg};
      r.peak_pitch_fraction = {0.45, 0.35, 0.55, 0.04};
      r.anteroposterior_m = {0.55, 0.40, 0.70, 0.06};
      r.vertical_m = {0.03, 0.01, 0.05, 0.008};
      r.vertical_onset_fraction = {0.20, 0.15, 0.30, 0.03};
      break;
    default: throw std::invalid_argument("locomotion.task: unknown task");
  }
  return r;
}

LocomotionParams nominal_locomotion(LocomotionTask task) {
  const LocomotionRanges r = locomotion_ranges(task);
  return {task,
          r.duration_s.nominal,
          r.peak_pitch_rad.nominal,
          r.peak_pitch_fraction.nominal,
          r.anteroposterior_m.nominal,
          r.vertical_m.nominal,
          r.vertical_onset_fraction.nominal};
}

void validate(const LocomotionParams& p) {
  const LocomotionRanges r = locomotion_ranges(p.task);
  const std::string prefix = "locomotion." + std::string(locomotion_task_name(p.task)) + ".";
  auto check = [&](double value, const ParameterRange& range, const char* name) {
    if (!(value >= range.min && value <= range.max)) {
      std::ostringstream msg;
      msg << prefix << name << ": " << value << " is outside [" << range.min << ", " << range.max << "]";
      throw std::invalid_argument(msg.str());
    }
  };
  check(p.duration_s, r.duration_s, "duration_s");
  check(p.peak_pitch_rad, r.peak_pitch_rad, "peak_pitch_rad");
  check(p.peak_pitch_fraction, r.peak_pitch_fraction, "peak_pitch_fraction");
  check(p.anteroposterior_m, r.anteroposterior_m, "anteroposterior_m");
  check(p.vertical_m, r.vertical_m, "vertical_m");
  check(p.vertical_onset_fraction, r.vertical_onset_fraction, "vertical_onset_fraction");
}

LocomotionParams draw_subject(LocomotionTask task, std::uint64_t seed, std::uint64_t subject) {
  const LocomotionRanges r = locomotion_ranges(task);
  // One stream per (task, subject): adding a task or a subject never shifts another's draws.
  auto rng = hil::device::Rng::for_stream(seed, (subject << 2) | static_cast<std::uint64_t>(task));
  auto draw = [&](const ParameterRange& range) {
    return std::clamp(range.nominal + range.sd * rng.normal(), range.min, range.max);
  };
  LocomotionParams p;
  p.task = task;
  p.duration_s = draw(r.duration_s);
  p.peak_pitch_rad = draw(r.peak_pitch_rad);
  p.peak_pitch_fraction = draw(r.peak_pitch_fraction);
  p.anteroposterior_m = draw(r.anteroposterior_m);
  p.vertical_m = draw(r.vertical_m);
  p.vertical_onset_fraction = draw(r.vertical_onset_fraction);
  return p;
}

LocomotionTrajectory::LocomotionTrajectory(const LocomotionParams& params, const LocomotionPlacement& placement)
    : params_(params), placement_(placement) {
  validate(params_);
  if (!(placement.start_time_s >= 0.0) || !std::isfinite(placement.start_time_s)) {
    throw std::invalid_argument("locomotion.start_time_s: must be >= 0");
  }
  if (!(placement.gravity_m_s2 >= 0.0)) throw std::invalid_argument("locomotion.gravity_m_s2: must be >= 0");
  placement_.mounting.normalize();
}

SagittalSample LocomotionTrajectory::sagittal_forward(double tau) const {
  const LocomotionParams& p = params_;
  const double T = p.duration_s;
  SagittalSample s;
  if (p.task == LocomotionTask::gait_initiation) {
    // Anticipatory adjustments first, then the step: forward lean, forward travel, a dip of L5 while
    // the stepping foot swings; all back to still with the feet aligned.
    s.pitch_rad = bump(p.peak_pitch_rad, 0.1 * T, p.peak_pitch_fraction * T, 0.9 * T, tau);
    s.anteroposterior_m = rise(p.anteroposterior_m, 0.15 * T, 0.95 * T, tau);
    s.vertical_m = bump(-p.vertical_m, p.vertical_onset_fraction * T, 0.55 * T, 0.9 * T, tau);
    return s;
  }
  // Sit-to-stand: trunk flexion to its peak near seat-off and back upright, the pelvis forward over the
  // feet, the rise starting near seat-off.
  const double peak_fraction =
      p.task == LocomotionTask::stand_to_sit ? 1.0 - p.peak_pitch_fraction : p.peak_pitch_fraction;
  s.pitch_rad = bump(p.peak_pitch_rad, 0.0, peak_fraction * T, T, tau);
  s.anteroposterior_m = rise(p.anteroposterior_m, 0.0, 0.8 * T, tau);
  s.vertical_m = rise(p.vertical_m, p.vertical_onset_fraction * T, T, tau);
  return s;
}

SagittalSample LocomotionTrajectory::sagittal(double t_s) const {
  const double T = params_.duration_s;
  const double tau = std::clamp(t_s - placement_.start_time_s, 0.0, T);
  if (params_.task != LocomotionTask::stand_to_sit) return sagittal_forward(tau);
  // Stand-to-sit: the sit-to-stand form played backwards from the standing pose, so it ends seated,
  // behind and below where it started. Under time reversal rates change sign, accelerations do not.
  const SagittalSample b = sagittal_forward(T - tau);
  const SagittalSample end = sagittal_forward(T);
  SagittalSample s;
  s.pitch_rad = {b.pitch_rad.value - end.pitch_rad.value, -b.pitch_rad.d1, b.pitch_rad.d2};
  s.anteroposterior_m = {b.anteroposterior_m.value - end.anteroposterior_m.value, -b.anteroposterior_m.d1,
                         b.anteroposterior_m.d2};
  s.vertical_m = {b.vertical_m.value - end.vertical_m.value, -b.vertical_m.d1, b.vertical_m.d2};
  return s;
}

Kinematics LocomotionTrajectory::at(double t_s) const {
  const SagittalSample s = sagittal(t_s);
  const Eigen::Quaterniond pitch(Eigen::AngleAxisd(s.pitch_rad.value, Eigen::Vector3d::UnitY()));
  Kinematics k;
  k.orientation = (pitch * placement_.mounting).normalized();
  k.position_m = placement_.initial_position_m +
                 Eigen::Vector3d(s.anteroposterior_m.value, 0.0, s.vertical_m.value);
  k.velocity_m_s = {s.anteroposterior_m.d1, 0.0, s.vertical_m.d1};
  k.acceleration_m_s2 = {s.anteroposterior_m.d2, 0.0, s.vertical_m.d2};
  // ω along world y; in the device frame R^T ω, and α likewise (the axis is fixed in the world).
  const Eigen::Quaterniond world_to_device = k.orientation.conjugate();
  k.angular_velocity_rad_s = world_to_device * Eigen::Vector3d(0.0, s.pitch_rad.d1, 0.0);
  k.angular_acceleration_rad_s2 = world_to_device * Eigen::Vector3d(0.0, s.pitch_rad.d2, 0.0);
  const Eigen::Vector3d gravity(0.0, 0.0, -placement_.gravity_m_s2);
  k.specific_force_m_s2 = world_to_device * (k.acceleration_m_s2 - gravity);
  return k;
}

}  // namespace hil::rig
