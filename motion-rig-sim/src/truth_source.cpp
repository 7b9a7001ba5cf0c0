#include "hil/rig/truth_source.hpp"

#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "hil/rig/calibration_motions.hpp"
#include "hil/rig/locomotion.hpp"
#include "hil/rig/recorded_motion.hpp"

namespace hil::rig {

namespace {

class LawSource final : public TruthSource {
 public:
  explicit LawSource(const hil::v1::RigConfig& c) : model_(c.law(), c.gravity_m_s2()) {}
  Kinematics at(std::int64_t t_ns) const override { return model_.at(static_cast<double>(t_ns) * 1e-9); }

 private:
  MotionLawModel model_;
};

// A schedule whose device origin stays at the start position (calibration) or moves relative to it.
class CalibrationSource final : public TruthSource {
 public:
  CalibrationSource(CalibrationSchedule schedule, Eigen::Vector3d origin_m, double start_s)
      : schedule_(std::move(schedule)), origin_m_(std::move(origin_m)), start_s_(start_s) {}
  Kinematics at(std::int64_t t_ns) const override {
    Kinematics k = schedule_.at(static_cast<double>(t_ns) * 1e-9 - start_s_);
    k.position_m += origin_m_;
    return k;
  }

 private:
  CalibrationSchedule schedule_;
  Eigen::Vector3d origin_m_;
  double start_s_;
};

class LocomotionSource final : public TruthSource {
 public:
  explicit LocomotionSource(LocomotionTrajectory trajectory) : trajectory_(std::move(trajectory)) {}
  Kinematics at(std::int64_t t_ns) const override { return trajectory_.at(static_cast<double>(t_ns) * 1e-9); }

 private:
  LocomotionTrajectory trajectory_;
};

class RecordedSource final : public TruthSource {
 public:
  explicit RecordedSource(const hil::v1::RigConfig& c) : motion_(c.law(), c.gravity_m_s2()) {}
  Kinematics at(std::int64_t t_ns) const override { return motion_.at(static_cast<double>(t_ns) * 1e-9); }

 private:
  RecordedMotion motion_;
};

// A combined law in closed form: the table (rotation about `axis`) rides on the carriage (translation
// along `translation_axis`), both with the law's shape.
class CombinedLawSource final : public TruthSource {
 public:
  explicit CombinedLawSource(const hil::v1::RigConfig& c)
      : rotation_(axis_law_for(single_axis_config(c, AxisKind::rotary).law())),
        translation_(axis_law_for(single_axis_config(c, AxisKind::linear).law())),
        placement_(rig_placement_for(c)) {}
  Kinematics at(std::int64_t t_ns) const override {
    const double t = static_cast<double>(t_ns) * 1e-9;
    const AxisSample r = sample(rotation_, t_ns, t), p = sample(translation_, t_ns, t);
    return rig_kinematics(placement_, &r, 0.0, &p, 0.0);
  }

 private:
  static AxisSample sample(const AxisLaw& law, std::int64_t t_ns, double t_s) {
    const AxisCommand c = law.at(t_s);
    AxisSample s;
    s.t_ns = t_ns;
    s.position = c.position;
    s.rate = c.rate;
    s.acceleration = c.acceleration;
    s.commanded_position = c.position;
    return s;
  }
  AxisLaw rotation_, translation_;
  RigPlacement placement_;
};

// The achieved motion of the servo axes (the rotary table, the linear carriage, or both), from
// trajectories built once for the run (or reused).
class ServoSource final : public TruthSource {
 public:
  explicit ServoSource(const hil::v1::RigConfig& c) : placement_(rig_placement_for(c)) {
    const auto kind = c.law().kind();
    if (kind == hil::v1::MOTION_KIND_ROTATION || kind == hil::v1::MOTION_KIND_COMBINED) {
      rotation_.emplace(single_axis_config(c, AxisKind::rotary), c.duration_ns(), c.trajectory_cache_dir());
    }
    if (kind == hil::v1::MOTION_KIND_TRANSLATION || kind == hil::v1::MOTION_KIND_COMBINED) {
      translation_.emplace(single_axis_config(c, AxisKind::linear), c.duration_ns(), c.trajectory_cache_dir());
    }
  }
  void prepare(std::int64_t t_end_ns) override {
    if (rotation_) rotation_->extend_to(t_end_ns);
    if (translation_) translation_->extend_to(t_end_ns);
  }
  const TrajectoryCacheStats* trajectory_stats() const override {
    return rotation_ ? &rotation_->stats() : &translation_->stats();
  }
  Kinematics at(std::int64_t t_ns) const override {
    AxisSample r, p;
    if (rotation_) r = sample(rotation_->trajectory(), t_ns);
    if (translation_) p = sample(translation_->trajectory(), t_ns);
    return rig_kinematics(placement_, rotation_ ? &r : nullptr, 0.0, translation_ ? &p : nullptr, 0.0);
  }

 private:
  static AxisSample sample(const ServoTrajectory& t, std::int64_t t_ns) {
    if (t_ns < 0 || t_ns % t.period_ns != 0 || t_ns / t.period_ns >= static_cast<std::int64_t>(t.size())) {
      throw std::out_of_range("rig: the servo trajectory has no sample at t = " + std::to_string(t_ns) +
                              " ns (it covers the run's duration_ns on the sample grid)");
    }
    const auto k = static_cast<std::size_t>(t_ns / t.period_ns);
    AxisSample s;
    s.t_ns = t_ns;
    s.position = t.position[k];
    s.rate = t.rate[k];
    s.acceleration = t.acceleration[k];
    return s;
  }
  RigPlacement placement_;
  std::optional<ServoTrajectoryBuilder> rotation_, translation_;
};

LocomotionParams locomotion_params_of(const hil::v1::MotionLaw& law) {
  LocomotionParams p;
  switch (law.locomotion_task()) {
    case hil::v1::LOCOMOTION_TASK_SIT_TO_STAND: p.task = LocomotionTask::sit_to_stand; break;
    case hil::v1::LOCOMOTION_TASK_STAND_TO_SIT: p.task = LocomotionTask::stand_to_sit; break;
    case hil::v1::LOCOMOTION_TASK_GAIT_INITIATION: p.task = LocomotionTask::gait_initiation; break;
    default: throw std::invalid_argument("motion.task: must be sit_to_stand, stand_to_sit or gait_initiation");
  }
  p.duration_s = law.locomotion_duration_s();
  p.peak_pitch_rad = law.locomotion_peak_pitch_rad();
  p.peak_pitch_fraction = law.locomotion_peak_pitch_fraction();
  p.anteroposterior_m = law.locomotion_anteroposterior_m();
  p.vertical_m = law.locomotion_vertical_m();
  p.vertical_onset_fraction = law.locomotion_vertical_onset_fraction();
  validate(p);
  return p;
}

}  // namespace

RigPlacement rig_placement_for(const hil::v1::RigConfig& c) {
  const auto& law = c.law();
  RigPlacement p;
  p.initial_orientation =
      Eigen::Quaterniond(rotation_from_ypr(law.initial_roll_rad(), law.initial_pitch_rad(), law.initial_yaw_rad()));
  p.initial_position_m = {law.initial_position_x_m(), law.initial_position_y_m(), law.initial_position_z_m()};
  if (law.kind() == hil::v1::MOTION_KIND_ROTATION || law.kind() == hil::v1::MOTION_KIND_TRANSLATION) {
    // The unit is mounted so that the table's axis (or the carriage's direction) is the law's device
    // axis at the start pose: world direction R0·n.
    p.rotation_axis_device = axis_vector(law.axis());
    p.translation_axis_device = axis_vector(law.axis());
  } else if (law.kind() == hil::v1::MOTION_KIND_COMBINED) {
    p.rotation_axis_device = axis_vector(law.axis());
    p.translation_axis_device = axis_vector(law.translation_axis());
  }
  p.gravity_m_s2 = c.gravity_m_s2();
  return p;
}

std::optional<PlacedCalibrationSchedule> calibration_schedule_for(const hil::v1::RigConfig& c) {
  const auto& law = c.law();
  if (law.kind() == hil::v1::MOTION_KIND_CALIBRATION_FACES) {
    StaticFacesOptions o;
    o.dwell_s = law.calibration_dwell_s();
    o.turn_s = law.calibration_turn_s();
    o.gravity_m_s2 = c.gravity_m_s2();
    return PlacedCalibrationSchedule{CalibrationSchedule::static_faces(o), law.start_time_s()};
  }
  if (law.kind() == hil::v1::MOTION_KIND_CALIBRATION_RATES) {
    ConstantRateOptions o;
    o.rates_deg_s.clear();
    for (const double r : law.calibration_rates_rad_s()) o.rates_deg_s.push_back(r * 180.0 / std::numbers::pi);
    o.plateau_s = law.calibration_dwell_s();
    o.ramp_s = law.calibration_ramp_s();
    o.rest_s = law.calibration_rest_s();
    o.turn_s = law.calibration_turn_s();
    o.gravity_m_s2 = c.gravity_m_s2();
    return PlacedCalibrationSchedule{CalibrationSchedule::constant_rates(o), law.start_time_s()};
  }
  return std::nullopt;
}

std::unique_ptr<TruthSource> make_commanded_source(const hil::v1::RigConfig& c) {
  const auto& law = c.law();
  const bool calibration = law.kind() == hil::v1::MOTION_KIND_CALIBRATION_FACES ||
                           law.kind() == hil::v1::MOTION_KIND_CALIBRATION_RATES;
  const bool sets_pose = calibration || law.kind() == hil::v1::MOTION_KIND_RECORDED;
  if (sets_pose && (law.initial_roll_rad() != 0 || law.initial_pitch_rad() != 0 || law.initial_yaw_rad() != 0)) {
    // The schedule's faces are the orientations; a start attitude would silently be ignored.
    throw std::invalid_argument(calibration ? "motion.initial_pose: calibration motions set the orientation themselves (position only)"
                                            : "motion.initial_pose: a recorded motion's file sets the pose");
  }
  if (law.kind() == hil::v1::MOTION_KIND_RECORDED &&
      (law.initial_position_x_m() != 0 || law.initial_position_y_m() != 0 || law.initial_position_z_m() != 0)) {
    throw std::invalid_argument("motion.initial_pose: a recorded motion's file sets the pose");
  }
  switch (law.kind()) {
    case hil::v1::MOTION_KIND_CALIBRATION_FACES:
    case hil::v1::MOTION_KIND_CALIBRATION_RATES: {
      auto placed = calibration_schedule_for(c);
      const RigPlacement p = rig_placement_for(c);
      return std::make_unique<CalibrationSource>(std::move(placed->schedule), p.initial_position_m, placed->start_time_s);
    }
    case hil::v1::MOTION_KIND_LOCOMOTION: {
      const RigPlacement p = rig_placement_for(c);
      LocomotionPlacement lp;
      lp.start_time_s = law.start_time_s();
      lp.initial_position_m = p.initial_position_m;
      lp.mounting = p.initial_orientation;
      lp.gravity_m_s2 = c.gravity_m_s2();
      return std::make_unique<LocomotionSource>(LocomotionTrajectory(locomotion_params_of(law), lp));
    }
    case hil::v1::MOTION_KIND_COMBINED: {
      rig_placement_for(c);  // both axes named
      return std::make_unique<CombinedLawSource>(c);
    }
    case hil::v1::MOTION_KIND_RECORDED: return std::make_unique<RecordedSource>(c);
    default: return std::make_unique<LawSource>(c);
  }
}

std::unique_ptr<TruthSource> make_truth_source(const hil::v1::RigConfig& c) {
  if (!c.servo().enabled()) return make_commanded_source(c);
  make_commanded_source(c);  // the law's own checks first
  if (c.duration_ns() <= 0) throw std::invalid_argument("rig.duration_ns: the servo needs the run's duration (> 0)");
  return std::make_unique<ServoSource>(c);
}

}  // namespace hil::rig
