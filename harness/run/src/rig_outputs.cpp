#include "hil/run/rig_outputs.hpp"

#include <cmath>
#include <numbers>

#include "hil/rig/recorded_motion.hpp"
#include "hil/rig/servo_trajectory.hpp"

namespace hil::harness {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// The angle of the rotation that takes b to a (rad, in [0, π]).
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = b.conjugate() * a;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

const char* motion_kind_name(hil::v1::MotionKind kind) {
  switch (kind) {
    case hil::v1::MOTION_KIND_STATIC: return "static";
    case hil::v1::MOTION_KIND_ROTATION: return "rotation";
    case hil::v1::MOTION_KIND_TRANSLATION: return "translation";
    case hil::v1::MOTION_KIND_CALIBRATION_FACES: return "calibration_faces";
    case hil::v1::MOTION_KIND_CALIBRATION_RATES: return "calibration_rates";
    case hil::v1::MOTION_KIND_LOCOMOTION: return "locomotion";
    case hil::v1::MOTION_KIND_COMBINED: return "combined";
    case hil::v1::MOTION_KIND_RECORDED: return "recorded";
    default: return "unknown";
  }
}

// A recorded motion: its samples, the smoother and the smoother's noise amplification (docs/motion-rig.md).
nlohmann::json recorded_report(const hil::v1::MotionLaw& law) {
  const hil::rig::RecordedMotion motion(law, 0.0);
  const auto& t = motion.spline().times();
  const auto gains = hil::rig::noise_gains(motion.spline());
  return {{"samples", t.size()},
          {"span_s", t.back() - t.front()},
          {"mean_rate_hz", static_cast<double>(t.size() - 1) / (t.back() - t.front())},
          {"smoothing_hz", law.recorded_smoothing_hz()},
          {"smoother", "cubic smoothing spline, knots at every sample, natural ends; orientation: the quaternion's components, renormalised"},
          {"lambda", motion.spline().lambda()},
          {"noise_gain", {{"acceleration_m_s2_per_m", gains.acceleration_per_m},
                          {"velocity_m_s_per_m", gains.velocity_per_m},
                          {"rate_rad_s_per_rad", gains.velocity_per_m},
                          {"angular_acceleration_rad_s2_per_rad", gains.acceleration_per_m},
                          {"meaning", "RMS of the estimate per unit standard deviation of white noise on the samples (position "
                                      "in m; orientation in rad about each axis), at the middle sample"}}}};
}

}  // namespace

void TrackingError::add(double angle_rad, double position_m) {
  angle_max_rad = std::max(angle_max_rad, angle_rad);
  position_max_m = std::max(position_max_m, position_m);
  angle_sum_sq += angle_rad * angle_rad;
  position_sum_sq += position_m * position_m;
  ++samples;
}

nlohmann::json TrackingError::to_json() const {
  const double n = samples > 0 ? static_cast<double>(samples) : 1.0;
  return {{"angle_max_deg", angle_max_rad * kDeg},
          {"angle_rms_deg", std::sqrt(angle_sum_sq / n) * kDeg},
          {"position_max_m", position_max_m},
          {"position_rms_m", std::sqrt(position_sum_sq / n)},
          {"samples", samples}};
}

RigOutputs::RigOutputs(const Scenario& scenario, const std::filesystem::path& vicon_csv)
    : scenario_(scenario), commanded_(hil::rig::make_commanded_source(scenario.rig)) {
  if (!scenario.vicon) return;
  vicon_.emplace(*scenario.vicon);
  if (vicon_csv.empty()) return;
  vicon_csv_ = CsvWriter(vicon_csv, {"frame", "t_vicon_s", "t_rig_s", "m1_x_m", "m1_y_m", "m1_z_m", "m2_x_m", "m2_y_m",
                                     "m2_z_m", "m3_x_m", "m3_y_m", "m3_z_m", "x_m", "y_m", "z_m", "qw", "qx", "qy",
                                     "qz", "roll_deg", "pitch_deg", "yaw_deg", "fit_rms_m"});
}

void RigOutputs::record(const hil::v1::RigStateBatch& batch) {
  const int64_t vicon_period_ns = vicon_ ? std::llround(1e9 / vicon_->options().sample_rate_hz) : 0;
  for (uint32_t j = 0; j < batch.pose_sample_count(); ++j) {
    const int64_t t_ns = batch.pose_t_first_ns() + static_cast<int64_t>(j) * batch.pose_sample_period_ns();
    const int p = static_cast<int>(j);
    hil::rig::RigidPose truth;
    truth.position_m = {batch.position_m(3 * p), batch.position_m(3 * p + 1), batch.position_m(3 * p + 2)};
    truth.orientation = Eigen::Quaterniond(batch.orientation_wxyz(4 * p), batch.orientation_wxyz(4 * p + 1),
                                           batch.orientation_wxyz(4 * p + 2), batch.orientation_wxyz(4 * p + 3));
    const hil::rig::Kinematics c = commanded_->at(t_ns);
    tracking_.add(angle_between(truth.orientation, c.orientation), (truth.position_m - c.position_m).norm());
    if (!vicon_) continue;
    // Frame k is taken at VICON time k·period, i.e. at rig time k·period − trigger offset.
    const int64_t t_vicon_ns = t_ns + vicon_->options().trigger_offset_ns;
    if (t_vicon_ns < 0 || t_vicon_ns % vicon_period_ns != 0) continue;
    const int64_t k = t_vicon_ns / vicon_period_ns;
    const hil::rig::ViconFrame f = vicon_->sample(k, truth);
    ++vicon_frames_;
    vicon_poses_.push_back({static_cast<double>(t_ns) * 1e-9, f.pose.orientation, f.pose.position_m});
    vicon_fit_rms_max_m_ = std::max(vicon_fit_rms_max_m_, f.fit_rms_m);
    vicon_error_.add(angle_between(f.pose.orientation, truth.orientation), (f.pose.position_m - truth.position_m).norm());
    if (!vicon_csv_.is_open()) continue;
    vicon_csv_.add(k).add(static_cast<double>(t_vicon_ns) * 1e-9).add(static_cast<double>(t_ns) * 1e-9);
    for (const auto& m : f.markers_world_m) vicon_csv_.add(m.x()).add(m.y()).add(m.z());
    const auto& q = f.pose.orientation;
    vicon_csv_.add(f.pose.position_m.x()).add(f.pose.position_m.y()).add(f.pose.position_m.z());
    vicon_csv_.add(q.w()).add(q.x()).add(q.y()).add(q.z());
    // Z-Y-X yaw-pitch-roll, as truth.csv.
    const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
    vicon_csv_.add(std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)) * kDeg);
    vicon_csv_.add(std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0)) * kDeg);
    vicon_csv_.add(std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)) * kDeg);
    vicon_csv_.add(f.fit_rms_m);
    vicon_csv_.end_row();
  }
}

void RigOutputs::close() { vicon_csv_.close(); }

void RigOutputs::report(nlohmann::json& summary) const {
  const auto& rig = scenario_.rig;
  const auto& law = rig.law();
  nlohmann::json r;
  r["motion_kind"] = motion_kind_name(law.kind());
  r["truth"] = rig.servo().enabled() ? "servo: the DMC-1410 model's achieved motion" : "the commanded motion";
  const double rate_hz = rig.pose_sample_period_ns() > 0 ? 1e9 / static_cast<double>(rig.pose_sample_period_ns()) : 0;
  r["tracking_error"] = tracking_.to_json();
  r["tracking_error"]["against"] = "the commanded motion, on the truth grid";
  r["tracking_error"]["rate_hz"] = rate_hz;
  // Paper II.C: the rig's accuracy at maximal bench conditions.
  r["paper_rig_figure"] = {{"angle_deg", 2e-2}, {"position_m", 1e-3}, {"source", "paper II.C, at maximal bench conditions"}};
  r["within_paper_figure"] = tracking_.angle_max_rad * kDeg < 2e-2 && tracking_.position_max_m < 1e-3;
  if (rig.servo().enabled()) {
    const auto& s = rig.servo();
    nlohmann::json files = nlohmann::json::array();
    for (const auto axis : {hil::rig::AxisKind::rotary, hil::rig::AxisKind::linear}) {
      const auto single = hil::rig::single_axis_config(rig, axis);
      const bool on_axis = single.law().kind() == (axis == hil::rig::AxisKind::rotary ? hil::v1::MOTION_KIND_ROTATION
                                                                                       : hil::v1::MOTION_KIND_TRANSLATION);
      if (on_axis) files.push_back(hil::rig::servo_trajectory_file_name(hil::rig::servo_trajectory_key(single)));
    }
    r["servo"] = {{"axis", law.kind() == hil::v1::MOTION_KIND_ROTATION      ? "rotary table"
                           : law.kind() == hil::v1::MOTION_KIND_TRANSLATION ? "linear carriage"
                                                                            : "rotary table on the linear carriage"},
                  {"gear_ratio", s.gear_ratio()},
                  {"payload_inertia_kg_m2", s.payload_inertia_kg_m2()},
                  {"drive_ratio_m_per_rad", s.drive_ratio_m_per_rad()},
                  {"payload_mass_kg", s.payload_mass_kg()},
                  {"coulomb_friction_nm", s.coulomb_friction_nm()},
                  {"viscous_friction_nm_s_per_rad", s.viscous_friction_nm_s_per_rad()},
                  {"current_limit_a", s.current_limit_a()},
                  {"trajectory_files", files}};
  }
  if (law.kind() == hil::v1::MOTION_KIND_LOCOMOTION) {
    r["locomotion"] = {{"duration_s", law.locomotion_duration_s()},
                       {"peak_pitch_deg", law.locomotion_peak_pitch_rad() * kDeg},
                       {"peak_pitch_fraction", law.locomotion_peak_pitch_fraction()},
                       {"anteroposterior_m", law.locomotion_anteroposterior_m()},
                       {"vertical_m", law.locomotion_vertical_m()},
                       {"vertical_onset_fraction", law.locomotion_vertical_onset_fraction()},
                       {"drawn_from", "hil::device::Rng::for_stream(seed, subject * 4 + task), docs/motion-rig.md"}};
  }
  if (law.kind() == hil::v1::MOTION_KIND_RECORDED) {
    r["recorded"] = recorded_report(law);
    r["recorded"]["file"] = scenario_.recorded_file.filename().string();
  }
  if (!scenario_.board_layout_file.empty()) r["board_layout"] = scenario_.board_layout_file.filename().string();
  summary["rig"] = r;
  if (!vicon_) return;
  const auto& o = vicon_->options();
  nlohmann::json v;
  v["frames"] = vicon_frames_;
  v["sample_rate_hz"] = o.sample_rate_hz;
  v["marker_noise_sd_m"] = o.marker_noise_sd_m;
  v["trigger"] = {{"offset_ns", o.trigger_offset_ns},
                  {"meaning", "VICON frame k is taken at VICON time k/rate = rig time k/rate - offset_ns"}};
  v["reconstruction_error"] = vicon_error_.to_json();
  v["reconstruction_error"]["against"] = "the truth at the frame's rig time";
  v["fit_rms_max_m"] = vicon_fit_rms_max_m_;
  v["paper_vicon_figure"] = {{"angle_deg", 1e-2}, {"position_m", 5e-4}, {"source", "paper II.D"}};
  v["rng"] = {{"seed", o.seed}, {"stream", o.stream}};
  summary["vicon"] = v;
}

}  // namespace hil::harness
