#include "hil/analysis/pose_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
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
// h²/8·|a| ≈ 2.5e-6 m on the paper's translation, is far below the device's).
class TruthInterpolant {
 public:
  explicit TruthInterpolant(const std::vector<TruthPose>& truth) : truth_(truth) {}
  TruthPose at(double t_s) const {
    if (t_s <= truth_.front().t_s) return with_time(truth_.front(), t_s);
    if (t_s >= truth_.back().t_s) return with_time(truth_.back(), t_s);
    const auto it = std::upper_bound(truth_.begin(), truth_.end(), t_s,
                                     [](double t, const TruthPose& p) { return t < p.t_s; });
    const TruthPose& b = *it;
    const TruthPose& a = *(it - 1);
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
  const std::vector<TruthPose>& truth_;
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

PoseComparison compare_pose(const DecodedImu& decoded, const std::vector<TruthPose>& truth,
                            const PoseComparisonOptions& options) {
  if (decoded.t_s.size() < 2) throw std::invalid_argument("pose comparison: fewer than two decoded scans");
  if (truth.empty()) throw std::invalid_argument("pose comparison: no truth");
  const TruthInterpolant true_pose(truth);

  hil::reconstruction::ImuRecord record;
  record.t_s.reserve(decoded.t_s.size());
  for (size_t i = 0; i < decoded.t_s.size(); ++i) {
    record.t_s.push_back(decoded.t_s[i] - options.lag_s);
    record.angular_velocity_rad_s.push_back(options.gyroscope.apply(decoded.gyro_rad_s[i]));
    record.specific_force_m_s2.push_back(options.accelerometer.apply(decoded.acc_m_s2[i]));
  }
  const TruthPose start = true_pose.at(record.t_s.front());
  hil::reconstruction::InitialState initial;
  initial.t_s = record.t_s.front();
  initial.orientation = start.orientation.toRotationMatrix();
  initial.position_m = start.position_m;
  hil::reconstruction::ReconstructionOptions reconstruction = options.reconstruction;
  reconstruction.gravity_m_s2 = options.gravity_m_s2;
  const auto trajectory = hil::reconstruction::reconstruct(record, initial, reconstruction);

  PoseComparison out;
  Stats angle, displacement, roll, pitch, yaw, anteroposterior, vertical;
  for (const auto& estimate : trajectory.samples) {
    const TruthPose t = true_pose.at(estimate.t_s);
    const Eigen::Matrix3d r_true = t.orientation.toRotationMatrix();
    const auto true_angles = nautical_from_rotation(r_true);
    const double angle_deg = rotation_angle_between_rad(r_true, estimate.orientation) * kDeg;
    const Eigen::Vector3d nautical((wrap_deg((estimate.angles.roll_rad - true_angles.roll_rad) * kDeg)),
                                   wrap_deg((estimate.angles.pitch_rad - true_angles.pitch_rad) * kDeg),
                                   wrap_deg((estimate.angles.yaw_rad - true_angles.yaw_rad) * kDeg));
    const double d_m = (estimate.position_m - t.position_m).norm();
    out.t_s.push_back(estimate.t_s);
    out.estimated.push_back(estimate);
    out.truth.push_back(t);
    out.angle_error_deg.push_back(angle_deg);
    out.nautical_error_deg.push_back(nautical);
    out.displacement_error_m.push_back(d_m);
    angle.add(angle_deg);
    displacement.add(d_m);
    roll.add(std::abs(nautical.x()));
    pitch.add(std::abs(nautical.y()));
    yaw.add(std::abs(nautical.z()));
    anteroposterior.add(std::abs(estimate.position_m.x() - t.position_m.x()));
    vertical.add(std::abs(estimate.position_m.z() - t.position_m.z()));
  }
  const char* interpolation = options.reconstruction.interpolation == hil::reconstruction::Interpolation::cubic_spline
                                  ? "cubic_spline"
                                  : options.reconstruction.interpolation == hil::reconstruction::Interpolation::linear
                                        ? "linear"
                                        : "zero_order_hold";
  nlohmann::json s = {
      {"samples", out.t_s.size()},
      {"t_first_s", out.t_s.front()},
      {"t_last_s", out.t_s.back()},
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
      {"final_position_m", {out.estimated.back().position_m.x(), out.estimated.back().position_m.y(),
                            out.estimated.back().position_m.z()}},
      {"solver", {{"steps", trajectory.stats.solver_steps},
                  {"rhs_evaluations", trajectory.stats.solver_rhs_evaluations},
                  {"quadrature_evaluations", trajectory.stats.quadrature_evaluations},
                  {"max_orthogonality_error", trajectory.stats.max_orthogonality_error}}}};
  // A coarse time series of the errors (every 0.25 s of motion time) for campaigns: the growth of the
  // orientation error against eq. 7 is fitted over trials from it.
  nlohmann::json series_t = nlohmann::json::array(), series_angle = nlohmann::json::array(),
                 series_displacement = nlohmann::json::array();
  constexpr double kSeriesStepS = 0.25;
  double next_t = std::ceil(out.t_s.front() / kSeriesStepS) * kSeriesStepS;
  for (size_t i = 0; i < out.t_s.size(); ++i) {
    if (out.t_s[i] + 1e-9 < next_t) continue;
    series_t.push_back(next_t);
    series_angle.push_back(out.angle_error_deg[i]);
    series_displacement.push_back(out.displacement_error_m[i]);
    next_t += kSeriesStepS;
  }
  s["series"] = {{"t_s", series_t}, {"angle_error_deg", series_angle}, {"displacement_error_m", series_displacement}};
  if (options.displacement_candidates) {
    DisplacementCandidates candidates(record, initial, reconstruction);
    for (size_t i = 0; i < out.t_s.size(); ++i) {
      candidates.add(out.t_s[i], out.estimated[i].orientation, out.estimated[i].position_m,
                     out.truth[i].orientation.toRotationMatrix(), out.truth[i].position_m);
    }
    s["displacement_candidates"] = candidates.finish();
  }
  out.summary = s;
  return out;
}

void write_pose_csv(const std::filesystem::path& file, const PoseComparison& c, const std::function<bool()>& stop_requested) {
  CsvWriter csv(file, {"t_s", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "true_x_m", "true_y_m",
                       "true_z_m", "true_roll_deg", "true_pitch_deg", "true_yaw_deg", "angle_error_deg",
                       "roll_error_deg", "pitch_error_deg", "yaw_error_deg", "displacement_error_m"});
  for (size_t i = 0; i < c.t_s.size(); ++i) {
    constexpr size_t kRowsBetweenPolls = 4096;
    if (stop_requested && i % kRowsBetweenPolls == 0 && stop_requested()) {
      csv = CsvWriter();
      std::error_code ignored;
      std::filesystem::remove(file, ignored);
      throw hil::reconstruction::ReconstructionInterrupted("pose.csv abandoned at row " + std::to_string(i));
    }
    const auto& e = c.estimated[i];
    const auto true_angles = nautical_from_rotation(c.truth[i].orientation.toRotationMatrix());
    csv.add(c.t_s[i]);
    for (int a = 0; a < 3; ++a) csv.add(e.position_m[a]);
    csv.add(e.angles.roll_rad * kDeg).add(e.angles.pitch_rad * kDeg).add(e.angles.yaw_rad * kDeg);
    for (int a = 0; a < 3; ++a) csv.add(c.truth[i].position_m[a]);
    csv.add(true_angles.roll_rad * kDeg).add(true_angles.pitch_rad * kDeg).add(true_angles.yaw_rad * kDeg);
    csv.add(c.angle_error_deg[i]);
    for (int a = 0; a < 3; ++a) csv.add(c.nautical_error_deg[i][a]);
    csv.add(c.displacement_error_m[i]);
    csv.end_row();
  }
  csv.close();
}

void write_pose_plot(const std::filesystem::path& svg, const std::string& title, const PoseComparison& c) {
  const size_t n = c.t_s.size();
  auto series = [&](const std::string& label, const std::string& colour, auto&& value) {
    PlotSeries s{label, colour, c.t_s, std::vector<double>(n)};
    for (size_t i = 0; i < n; ++i) s.value[i] = value(i);
    return s;
  };
  std::vector<PlotPanel> panels;
  const char* angle_names[3] = {"roll", "pitch", "yaw"};
  for (int a = 0; a < 3; ++a) {
    panels.push_back({std::string(angle_names[a]) + " [deg]",
                      {series("truth", "#999999",
                              [&](size_t i) {
                                const auto t = nautical_from_rotation(c.truth[i].orientation.toRotationMatrix());
                                return (a == 0 ? t.roll_rad : a == 1 ? t.pitch_rad : t.yaw_rad) * kDeg;
                              }),
                       series("reconstructed", "#1f5fbf", [&](size_t i) {
                         const auto& e = c.estimated[i].angles;
                         return (a == 0 ? e.roll_rad : a == 1 ? e.pitch_rad : e.yaw_rad) * kDeg;
                       })}});
  }
  const char* axis_names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    panels.push_back({std::string(axis_names[a]) + " [m]",
                      {series("truth", "#999999", [&](size_t i) { return c.truth[i].position_m[a]; }),
                       series("reconstructed", "#1f5fbf", [&](size_t i) { return c.estimated[i].position_m[a]; })}});
  }
  panels.push_back({"orientation error [deg]", {series("angle error", "#c0392b", [&](size_t i) { return c.angle_error_deg[i]; })}});
  panels.push_back({"displacement error [m]",
                    {series("displacement error", "#c0392b", [&](size_t i) { return c.displacement_error_m[i]; })}});
  write_svg_plot(svg, title, panels);
}

}  // namespace hil::harness
