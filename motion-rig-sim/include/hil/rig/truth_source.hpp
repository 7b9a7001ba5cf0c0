// Where the rig's truth comes from: the commanded law in closed form, a calibration schedule, a
// locomotion task, or the servo's achieved motion (docs/motion-rig.md: truth sources).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

#include "hil/rig/calibration_motions.hpp"
#include "hil/rig/motion_law.hpp"
#include "hil/rig/servo_trajectory.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::rig {

class TruthSource {
 public:
  virtual ~TruthSource() = default;
  // Makes every instant up to t_end_ns available to at() (the servo computes its trajectory as the
  // run goes, one quantum at a time); the closed-form sources need nothing.
  virtual void prepare(std::int64_t /*t_end_ns*/) {}
  virtual Kinematics at(std::int64_t t_ns) const = 0;
  // Where a servo trajectory came from (nullptr for the other sources).
  virtual const TrajectoryCacheStats* trajectory_stats() const { return nullptr; }
};

// The commanded motion of the configuration (the law, schedule or task itself), ignoring the servo.
// Throws std::invalid_argument naming the field.
std::unique_ptr<TruthSource> make_commanded_source(const hil::v1::RigConfig& config);

// The truth the rig publishes: the servo's achieved motion when config.servo().enabled(), else the
// commanded motion. With the servo, t_ns must lie on the configuration's sample grid within
// [0, config.duration_ns()].
std::unique_ptr<TruthSource> make_truth_source(const hil::v1::RigConfig& config);

// The calibration schedule of a calibration motion (faces or rates), with the motion time at which it
// starts (the law's start_time_s); nullopt for any other kind. What `hil calibrate` averages over.
struct PlacedCalibrationSchedule {
  CalibrationSchedule schedule;
  double start_time_s = 0;
};
std::optional<PlacedCalibrationSchedule> calibration_schedule_for(const hil::v1::RigConfig& config);

// The calibration schedule or locomotion trajectory of a configuration (for their own checks).
RigPlacement rig_placement_for(const hil::v1::RigConfig& config);

}  // namespace hil::rig
