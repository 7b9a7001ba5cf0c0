#include "hil/analysis/pose_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>

#include "hil/analysis/displacement_candidates.hpp"
#include "hil/report/csv.hpp"
#include "hil/report/plot.hpp"
#include "hil/reconstruction/nautical.hpp"

namespace hil::harness {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
using hil::reconstruction::nautical_from_rotation;
using hil::reconstruction::rotation_angle_between_rad;

double wrap_deg(double a) { return std::remainder(a, 360.0); }

// The truth between its samples (1 kHz): slerp for the orientation, linear for the position (its error,
// h²/8·|a| ≈ 2.5e-6 m on the paper's translation, is far below the device's). Queries come in time
// order, so each search starts where the previous one ended.
class TruthInterpolant {
 public:
  explicit TruthInterpolant(const TruthPoses& truth) : truth_(truth), front_(truth.at(0)), back_(truth.at(truth.size() - 1)) {}
  TruthPose at(double t_s) const {
    if (t_s <= front_.t_s) return with_time(front_, t_s);
    if (t_s >= back_.t_s) return with_time(back_, t_s);
    const size_t after = truth_.upper_bound(t_s, hint_);
    hint_ = after;
    const TruthPose b = truth_.at(after);
    const TruthPose a = truth_.at(after - 1);
    const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
    TruthPose p;
    p.t_s = t_s;
    p.orientation = a.orientation.slerp(u, b.orientation);
    p.position_m = (1 - u) * a.position_m + u * b.position_m;
    return p;
  }

 private:
  static TruthPose with_time(TruthPose p, double t_s) {
    p.t_s = t_s;
    return p;
  }
  const TruthPoses& truth_;
  TruthPose front_, back_;
  mutable size_t hint_ = 0;
};

struct Stats {
  double final = 0, max = 0, sum_sq = 0, sum = 0;
  size_t n = 0;
  void add(double v) {
    final = v;
    max = std::max(max, v);
    sum += v;
    sum_sq += v * v;
    ++n;
  }
  nlohmann::json json(const std::string& unit) const {
    return {{"final_" + unit, final},
            {"max_" + unit, max},
            {"mean_" + unit, n ? sum / static_cast<double>(n) : 0.0},
            {"rms_" + unit, n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0}};
  }
};

}  // namespace

size_t HeldTruthPoses::upper_bound(double t_s, size_t) const {
  return static_cast<size_t>(std::upper_bound(poses_.begin(), poses_.end(), t_s,
                                              [](double t, const TruthPose& p) { return t < p.t_s; }) -
                             poses_.begin());
}

void SpilledTruthPoses::append(const TruthPose& pose) {
  const auto& q = pose.orientation;
  const double record[8] = {pose.t_s, q.w(), q.x(), q.y(), q.z(), pose.position_m.x(), pose.position_m.y(), pose.position_m.z()};
  file_.append(record);
}

TruthPose SpilledTruthPoses::at(size_t i) const {
  const double* r = file_.at(i);
  TruthPose pose;
  pose.t_s = r[0];
  pose.orientation = Eigen::Quaterniond(r[1], r[2], r[3], r[4]);
  pose.position_m = Eigen::Vector3d(r[5], r[6], r[7]);
  return pose;
}

namespace {

// The reconstruction's record and spline in scratch files: O(block) memory whatever the record's length.
class SpilledRecordStore : public hil::reconstruction::RecordStore {
 public:
  explicit SpilledRecordStore(size_t doubles_per_record) : file_(doubles_per_record) {}
  void append(std::span<const double> record) override { file_.append(record); }
  size_t size() const override { return file_.size(); }
  const double* at(size_t i) const override { return file_.at(i); }

 private:
  SpillFile file_;
};

}  // namespace

nlohmann::json compare_pose(const DecodedScans& scans, const TruthPoses& truth, const PoseComparisonOptions& options,
                            const std::function<void(const ComparedPose&)>& on_pose) {
  if (truth.size() == 0) throw std::invalid_argument("pose comparison: no truth");
  const TruthInterpolant true_pose(truth);

  // The decoded scans, shifted by the lag and calibrated, become the record on disk as they come. The
  // displacement candidates reconstruct once more from their own copy: held, only when asked.
  hil::reconstruction::StreamedRecordInterpolant record(
      options.reconstruction.interpolation,
      [](size_t width) -> std::unique_ptr<hil::reconstruction::RecordStore> { return std::make_unique<SpilledRecordStore>(width); });
  hil::reconstruction::ImuRecord held;
  scans([&](double t_s, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& acc_m_s2, double) {
    const double t = t_s - options.lag_s;
    const Eigen::Vector3d omega = options.gyroscope.apply(gyro_rad_s);
    const Eigen::Vector3d force = options.accelerometer.apply(acc_m_s2);
    record.append(t, omega, force);
    if (options.displacement_candidates) {
      held.t_s.push_back(t);
      held.angular_velocity_rad_s.push_back(omega);
      held.specific_force_m_s2.push_back(force);
    }
  });
  if (record.size() < 2) throw std::invalid_argument("pose comparison: fewer than two decoded scans");
  if (!record.finish(options.reconstruction.stop_requested)) {
    throw hil::reconstruction::ReconstructionInterrupted("reconstruction: interrupted while interpolating the record");
  }
  const TruthPose start = true_pose.at(record.t_first_s());
  hil::reconstruction::InitialState initial;
  initial.t_s = record.t_first_s();
  initial.orientation = start.orientation.toRotationMatrix();
  initial.position_m = start.position_m;
  hil::reconstruction::ReconstructionOptions reconstruction = options.reconstruction;
  reconstruction.gravity_m_s2 = options.gravity_m_s2;

  Stats angle, displacement, roll, pitch, yaw, anteroposterior, vertical;
  size_t samples = 0;
  double t_first = 0, t_last = 0;
  Eigen::Vector3d final_position = Eigen::Vector3d::Zero();
  // A coarse time series of the errors (every 0.25 s of motion time) for campaigns: the growth of the
  // orientation error against eq. 7 is fitted over trials from it.
  nlohmann::json series_t = nlohmann::json::array(), series_angle = nlohmann::json::array(),
                 series_displacement = nlohmann::json::array();
  constexpr double kSeriesStepS = 0.25;
  double next_t = 0;
  // The candidates keep their own copy of the record (they reconstruct once more): only when asked.
  std::optional<DisplacementCandidates> candidates;
  if (options.displacement_candidates) candidates.emplace(std::move(held), initial, reconstruction);
  const auto stats = hil::reconstruction::reconstruct(record, initial, reconstruction, [&](const hil::reconstruction::PoseSample& estimate) {
    const TruthPose t = true_pose.at(estimate.t_s);
    const Eigen::Matrix3d r_true = t.orientation.toRotationMatrix();
    const auto true_angles = nautical_from_rotation(r_true);
    const double angle_deg = rotation_angle_between_rad(r_true, estimate.orientation) * kDeg;
    const Eigen::Vector3d nautical((wrap_deg((estimate.angles.roll_rad - true_angles.roll_rad) * kDeg)),
                                   wrap_deg((estimate.angles.pitch_rad - true_angles.pitch_rad) * kDeg),
                                   wrap_deg((estimate.angles.yaw_rad - true_angles.yaw_rad) * kDeg));
    const double d_m = (estimate.position_m - t.position_m).norm();
    if (samples == 0) {
      t_first = estimate.t_s;
      next_t = std::ceil(t_first / kSeriesStepS) * kSeriesStepS + 0.0;  // + 0.0: 0, not -0, from a first pose before 0
    }
    ++samples;
    t_last = estimate.t_s;
    final_position = estimate.position_m;
    angle.add(angle_deg);
    displacement.add(d_m);
    roll.add(std::abs(nautical.x()));
    pitch.add(std::abs(nautical.y()));
    yaw.add(std::abs(nautical.z()));
    anteroposterior.add(std::abs(estimate.position_m.x() - t.position_m.x()));
    vertical.add(std::abs(estimate.position_m.z() - t.position_m.z()));
    if (!(estimate.t_s + 1e-9 < next_t)) {
      series_t.push_back(next_t);
      series_angle.push_back(angle_deg);
      series_displacement.push_back(d_m);
      next_t += kSeriesStepS;
    }
    if (candidates) candidates->add(estimate.t_s, estimate.orientation, estimate.position_m, r_true, t.position_m);
    if (on_pose) on_pose(ComparedPose{estimate, t, true_angles, angle_deg, nautical, d_m});
  });
  const char* interpolation = options.reconstruction.interpolation == hil::reconstruction::Interpolation::cubic_spline
                                  ? "cubic_spline"
                                  : options.reconstruction.interpolation == hil::reconstruction::Interpolation::linear
                                        ? "linear"
                                        : "zero_order_hold";
  nlohmann::json s = {
      {"samples", samples},
      {"t_first_s", t_first},
      {"t_last_s", t_last},
      {"lag_s", options.lag_s},
      {"calibration", options.calibration_source},
      {"initial_state", "truth pose at t_first_s, at rest"},
      {"interpolation", interpolation},
      {"angle_error", angle.json("deg")},
      {"displacement_error", displacement.json("m")},
      {"roll_error", roll.json("deg")},
      {"pitch_error", pitch.json("deg")},
      {"yaw_error", yaw.json("deg")},
      // The sagittal plane of the locomotion tasks (world x antero-posterior, z vertical, pitch about y).
      {"sagittal", {{"pitch_error", pitch.json("deg")},
                    {"anteroposterior_error", anteroposterior.json("m")},
                    {"vertical_error", vertical.json("m")}}},
      {"final_position_m", {final_position.x(), final_position.y(), final_position.z()}},
      {"solver", {{"steps", stats.solver_steps},
                  {"rhs_evaluations", stats.solver_rhs_evaluations},
                  {"quadrature_evaluations", stats.quadrature_evaluations},
                  {"max_orthogonality_error", stats.max_orthogonality_error}}}};
  s["series"] = {{"t_s", series_t}, {"angle_error_deg", series_angle}, {"displacement_error_m", series_displacement}};
  if (candidates) s["displacement_candidates"] = candidates->finish();
  return s;
}

PoseOutputs::PoseOutputs(const std::filesystem::path& pose_csv, bool plot)
    : csv_file_(pose_csv), plot_(plot), angle_truth_(3), angle_estimated_(3), position_truth_(3), position_estimated_(3) {
  if (pose_csv.empty()) return;
  csv_ = CsvWriter(pose_csv, {"t_s", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "true_x_m", "true_y_m",
                              "true_z_m", "true_roll_deg", "true_pitch_deg", "true_yaw_deg", "angle_error_deg",
                              "roll_error_deg", "pitch_error_deg", "yaw_error_deg", "displacement_error_m"});
}

void PoseOutputs::add(const ComparedPose& c) {
  const auto& e = c.estimated;
  const double t = e.t_s;
  const double estimated_deg[3] = {e.angles.roll_rad * kDeg, e.angles.pitch_rad * kDeg, e.angles.yaw_rad * kDeg};
  const double true_deg[3] = {c.true_angles.roll_rad * kDeg, c.true_angles.pitch_rad * kDeg, c.true_angles.yaw_rad * kDeg};
  if (plot_) {
    for (int a = 0; a < 3; ++a) {
      angle_truth_[a].add(t, true_deg[a]);
      angle_estimated_[a].add(t, estimated_deg[a]);
      position_truth_[a].add(t, c.truth.position_m[a]);
      position_estimated_[a].add(t, e.position_m[a]);
    }
    angle_error_.add(t, c.angle_error_deg);
    displacement_error_.add(t, c.displacement_error_m);
  }
  if (!csv_.is_open()) return;
  csv_.add(t);
  for (int a = 0; a < 3; ++a) csv_.add(e.position_m[a]);
  for (int a = 0; a < 3; ++a) csv_.add(estimated_deg[a]);
  for (int a = 0; a < 3; ++a) csv_.add(c.truth.position_m[a]);
  for (int a = 0; a < 3; ++a) csv_.add(true_deg[a]);
  csv_.add(c.angle_error_deg);
  for (int a = 0; a < 3; ++a) csv_.add(c.nautical_error_deg[a]);
  csv_.add(c.displacement_error_m);
  csv_.end_row();
}

void PoseOutputs::close_csv() { csv_.close(); }

void PoseOutputs::abandon_csv() {
  if (csv_file_.empty()) return;
  csv_ = CsvWriter();
  std::error_code ignored;
  std::filesystem::remove(csv_file_, ignored);
}

void PoseOutputs::write_plot(const std::filesystem::path& svg, const std::string& title) const {
  if (!plot_) throw std::logic_error("PoseOutputs::write_plot: made without a plot");
  std::vector<PlotPanel> panels;
  const char* angle_names[3] = {"roll", "pitch", "yaw"};
  for (int a = 0; a < 3; ++a) {
    panels.push_back({std::string(angle_names[a]) + " [deg]",
                      {angle_truth_[a].series("truth", "#999999"), angle_estimated_[a].series("reconstructed", "#1f5fbf")}});
  }
  const char* axis_names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    panels.push_back({std::string(axis_names[a]) + " [m]",
                      {position_truth_[a].series("truth", "#999999"), position_estimated_[a].series("reconstructed", "#1f5fbf")}});
  }
  panels.push_back({"orientation error [deg]", {angle_error_.series("angle error", "#c0392b")}});
  panels.push_back({"displacement error [m]", {displacement_error_.series("displacement error", "#c0392b")}});
  write_svg_plot(svg, title, panels);
}

}  // namespace hil::harness
