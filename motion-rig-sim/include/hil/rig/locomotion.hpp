// Locomotion tasks of the paper's clinical validation (II.D, Table IV) as smooth L5 trajectories in the
// sagittal plane: trunk pitch (flexion forward positive), antero-posterior and vertical displacement of
// the unit at L5. Every channel is built from minimum-jerk pieces, so each task starts and ends still
// with zero acceleration. Nominal values and ranges are assumptions: docs/motion-rig.md (locomotion)
// gives the reason for each. Per-subject variability is drawn from a seeded generator.
#pragma once

#include <cstdint>
#include <string_view>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "hil/rig/motion_law.hpp"

namespace hil::rig {

enum class LocomotionTask { sit_to_stand, stand_to_sit, gait_initiation };
std::string_view locomotion_task_name(LocomotionTask task);
// Parses the names above; throws std::invalid_argument naming field.
LocomotionTask locomotion_task_from_name(std::string_view name, std::string_view field = "locomotion.task");

struct LocomotionParams {
  LocomotionTask task = LocomotionTask::sit_to_stand;
  double duration_s = 1.2;
  double peak_pitch_rad = 0.6109;        // trunk flexion at its peak (35 deg)
  double peak_pitch_fraction = 0.4;      // time of the peak, fraction of the duration
  double anteroposterior_m = 0.20;       // forward displacement of L5 (stand-to-sit: backward)
  double vertical_m = 0.40;              // rise (sit-to-stand), drop (stand-to-sit), dip depth (gait)
  double vertical_onset_fraction = 0.35; // start of the vertical motion, fraction of the duration
};

// One parameter's nominal value, the range it may take, and its between-subject standard deviation.
struct ParameterRange {
  double nominal = 0, min = 0, max = 0, sd = 0;
};
struct LocomotionRanges {
  ParameterRange duration_s, peak_pitch_rad, peak_pitch_fraction, anteroposterior_m, vertical_m,
      vertical_onset_fraction;
};
LocomotionRanges locomotion_ranges(LocomotionTask task);
LocomotionParams nominal_locomotion(LocomotionTask task);

// Throws std::invalid_argument naming the field, e.g.
// "locomotion.sit_to_stand.duration_s: 3 is outside [0.9, 2]".
void validate(const LocomotionParams& params);

// One subject: each parameter normal(nominal, sd), clipped to its range; same (seed, subject) -> same
// parameters on every platform (hil::device::Rng).
LocomotionParams draw_subject(LocomotionTask task, std::uint64_t seed, std::uint64_t subject);

struct SagittalSample {
  ShapeSample pitch_rad;          // value, rad/s, rad/s²
  ShapeSample anteroposterior_m;  // value, m/s, m/s² (world +x forward)
  ShapeSample vertical_m;         // value, m/s, m/s² (world +z up)
};

// Where the unit is and how it is mounted at t = start: world x forward, y to the left, z up.
struct LocomotionPlacement {
  double start_time_s = 0.0;
  Eigen::Vector3d initial_position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond mounting = Eigen::Quaterniond::Identity();  // device -> world at zero pitch
  double gravity_m_s2 = 9.80665;
};

class LocomotionTrajectory {
 public:
  explicit LocomotionTrajectory(const LocomotionParams& params, const LocomotionPlacement& placement = {});

  // Relative to the start pose; still before start_time_s and after the end.
  SagittalSample sagittal(double t_s) const;
  // Pitch is a rotation about world y (flexion forward turns the trunk's up axis towards +x).
  Kinematics at(double t_s) const;
  double end_time_s() const { return placement_.start_time_s + params_.duration_s; }
  const LocomotionParams& params() const { return params_; }

 private:
  SagittalSample sagittal_forward(double tau_s) const;  // the sit-to-stand or gait form, tau in [0, T]
  LocomotionParams params_;
  LocomotionPlacement placement_;
};

}  // namespace hil::rig
