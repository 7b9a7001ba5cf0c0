#include "hil/analysis/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "hil/report/file_io.hpp"

namespace hil::harness {
namespace {

using hil::rig::CalibrationSegment;

// Mean and SD of the decoded triad over motion times [begin, end].
CalibrationPoint average(const DecodedImu& d, const std::vector<Eigen::Vector3d>& triad, double begin_s, double end_s,
                         double lag_s) {
  CalibrationPoint p;
  p.t_begin_s = begin_s;
  p.t_end_s = end_s;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < d.t_s.size(); ++k) {
    const double t = d.t_s[k] - lag_s;
    if (t < begin_s || t > end_s) continue;
    sum += triad[k];
    sum_sq += triad[k].cwiseProduct(triad[k]);
    ++p.samples;
  }
  if (p.samples == 0) return p;
  const double n = static_cast<double>(p.samples);
  p.measured_mean = sum / n;
  p.measured_sd = (sum_sq / n - p.measured_mean.cwiseProduct(p.measured_mean)).cwiseMax(0.0).cwiseSqrt();
  return p;
}

void require_samples(const CalibrationPoint& p) {
  if (p.samples < 2) {
    std::ostringstream window;
    window << p.t_begin_s << " .. " << p.t_end_s << " s";
    throw std::invalid_argument("calibration: the window \"" + p.label + "\" (" + window.str() +
                                ") holds no decoded scans: the run is shorter than its schedule, or lost its packets");
  }
}

// The axis carrying the imposed value (largest component), or -1 for a zero imposed vector.
int dominant_axis(const Eigen::Vector3d& v) {
  if (v.norm() < 1e-12) return -1;
  int i = 0;
  v.cwiseAbs().maxCoeff(&i);
  return i;
}

Eigen::Matrix3Xd columns(const std::vector<CalibrationPoint>& points, bool imposed) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    m.col(static_cast<Eigen::Index>(i)) = imposed ? points[i].imposed : points[i].measured_mean;
  }
  return m;
}

// Per channel, the mean reading over the points whose imposed input on that channel is zero.
Eigen::Vector3d zero_input_reading(const std::vector<CalibrationPoint>& points, const std::string& what) {
  Eigen::Vector3d zero;
  for (int axis = 0; axis < 3; ++axis) {
    double sum = 0;
    size_t n = 0;
    for (const auto& p : points) {
      if (std::abs(p.imposed[axis]) > 1e-9 * p.imposed.cwiseAbs().maxCoeff()) continue;
      sum += p.measured_mean[axis];
      ++n;
    }
    if (n == 0) throw std::invalid_argument(what + ": no window with a zero input on axis " + std::to_string(axis));
    zero[axis] = sum / static_cast<double>(n);
  }
  return zero;
}

// Eq. 4/5 on the readings minus the zero-input reading z, then offset = −C·z (calibrate()'s contract).
hil::reconstruction::CalibrationFit anchored_fit(const std::vector<CalibrationPoint>& points, const std::string& what) {
  const Eigen::Vector3d zero = zero_input_reading(points, what);
  const Eigen::Matrix3Xd measured = columns(points, false);
  auto fit = hil::reconstruction::fit_triad_calibration(columns(points, true), measured.colwise() - zero, false, what);
  fit.calibration.offset = -fit.calibration.matrix * zero;
  return fit;
}

TriadCharacteristics characterise(const std::vector<CalibrationPoint>& points,
                                  const hil::reconstruction::CalibrationFit& fit, double full_scale,
                                  const Eigen::Vector3d& lsb) {
  TriadCharacteristics c;
  c.full_scale = full_scale;
  const auto& cal = fit.calibration;
  std::vector<Eigen::Vector3d> calibrated;
  for (const auto& p : points) calibrated.push_back(cal.apply(p.measured_mean));
  for (int axis = 0; axis < 3; ++axis) {
    // Accuracy: worst error on this axis over every point.
    double worst = 0;
    for (size_t k = 0; k < points.size(); ++k) worst = std::max(worst, std::abs(calibrated[k][axis] - points[k].imposed[axis]));
    c.accuracy_pct_fs[axis] = 100 * worst / full_scale;
    // Nonlinearity: the per-axis best straight line through (imposed, calibrated) of the points that
    // excite only this axis (and the zero points), then the worst deviation from it.
    std::vector<std::pair<double, double>> xy;
    for (size_t k = 0; k < points.size(); ++k) {
      const int d = dominant_axis(points[k].imposed);
      if (d == axis || d < 0) xy.emplace_back(points[k].imposed[axis], calibrated[k][axis]);
    }
    if (xy.size() >= 3) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (auto [x, y] : xy) {
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
      }
      const double n = static_cast<double>(xy.size());
      const double denominator = n * sxx - sx * sx;
      if (denominator > 0) {
        const double slope = (n * sxy - sx * sy) / denominator, intercept = (sy - slope * sx) / n;
        double dev = 0;
        for (auto [x, y] : xy) dev = std::max(dev, std::abs(y - (slope * x + intercept)));
        c.nonlinearity_pct_fs[axis] = 100 * dev / full_scale;
      }
    }
    // Hysteresis: the same imposed vector reached more than once (rates swept up then down, a face
    // revisited) must read the same; the worst difference on this axis.
    double hysteresis = 0;
    for (size_t a = 0; a < points.size(); ++a) {
      for (size_t b = a + 1; b < points.size(); ++b) {
        if ((points[a].imposed - points[b].imposed).norm() > 1e-9) continue;
        hysteresis = std::max(hysteresis, std::abs(calibrated[a][axis] - calibrated[b][axis]));
      }
    }
    c.hysteresis_pct_fs[axis] = 100 * hysteresis / full_scale;
    // Crosstalk: the response on this axis to an input on another, per unit of that input; raw from the
    // unit's own transfer matrix M = C⁻¹ (what the nominal conversion reads per imposed unit), after
    // calibration from the calibrated points.
    const Eigen::Matrix3d m = cal.matrix.inverse();
    double raw = 0, after = 0;
    for (int j = 0; j < 3; ++j) {
      if (j == axis) continue;
      raw = std::max(raw, std::abs(m(axis, j) / m(j, j)));
    }
    for (size_t k = 0; k < points.size(); ++k) {
      const int d = dominant_axis(points[k].imposed);
      if (d < 0 || d == axis) continue;
      // Relative to the on-axis input, after removing this axis's reading at zero input (the offset).
      after = std::max(after, std::abs(calibrated[k][axis] - points[k].imposed[axis]) / std::abs(points[k].imposed[d]));
    }
    c.crosstalk_raw_pct_fs[axis] = 100 * raw;
    c.crosstalk_pct_fs[axis] = 100 * after;
    // Resolution: one sample's spread at rest, or one LSB when the noise is below it.
    double sd_at_rest = 0;
    size_t rest_points = 0;
    for (const auto& p : points) {
      if (p.imposed.norm() > 1e-12 && dominant_axis(p.imposed) == axis) continue;  // the still windows
      sd_at_rest = std::max(sd_at_rest, p.measured_sd[axis]);
      ++rest_points;
    }
    c.resolution[axis] = std::max(lsb[axis], rest_points ? sd_at_rest : 0.0);
  }
  return c;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json mat(const Eigen::Matrix3d& m) { return {vec(m.row(0)), vec(m.row(1)), vec(m.row(2))}; }

nlohmann::json triad_json(const hil::reconstruction::CalibrationFit& fit, const TriadCharacteristics& c,
                          const std::vector<CalibrationPoint>& points, const char* unit) {
  nlohmann::json p = nlohmann::json::array();
  for (const auto& point : points) {
    p.push_back({{"label", point.label},
                 {"t_begin_s", point.t_begin_s},
                 {"t_end_s", point.t_end_s},
                 {"samples", point.samples},
                 {std::string("imposed_") + unit, vec(point.imposed)},
                 {std::string("measured_mean_") + unit, vec(point.measured_mean)},
                 {std::string("measured_sd_") + unit, vec(point.measured_sd)}});
  }
  return {{"matrix", mat(fit.calibration.matrix)},
          {std::string("offset_") + unit, vec(fit.calibration.offset)},
          {std::string("residual_rms_") + unit, vec(fit.residual_rms)},
          {std::string("residual_max_") + unit, vec(fit.residual_max)},
          {"condition_number", fit.condition_number},
          {"characteristics",
           {{std::string("full_scale_") + unit, c.full_scale},
            {"accuracy_pct_fs", vec(c.accuracy_pct_fs)},
            {"nonlinearity_pct_fs", vec(c.nonlinearity_pct_fs)},
            {"hysteresis_pct_fs", vec(c.hysteresis_pct_fs)},
            {"crosstalk_raw_pct", vec(c.crosstalk_raw_pct_fs)},
            {"crosstalk_pct", vec(c.crosstalk_pct_fs)},
            {std::string("resolution_") + unit, vec(c.resolution)}}},
          {"points", p}};
}

Eigen::Vector3d read_vec(const nlohmann::json& j, const std::filesystem::path& file, const std::string& field) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error(file.string() + ": " + field + ": expected 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw std::runtime_error(file.string() + ": " + field + ": expected 3 numbers");
    v[i] = j[i].get<double>();
  }
  return v;
}

hil::reconstruction::TriadCalibration read_triad(const nlohmann::json& root, const std::filesystem::path& file,
                                                 const std::string& name, const std::string& offset_field) {
  if (!root.contains(name)) throw std::runtime_error(file.string() + ": " + name + ": missing");
  const auto& t = root[name];
  if (!t.contains("matrix") || !t["matrix"].is_array() || t["matrix"].size() != 3) {
    throw std::runtime_error(file.string() + ": " + name + ".matrix: expected 3 rows of 3 numbers");
  }
  hil::reconstruction::TriadCalibration c;
  for (int r = 0; r < 3; ++r) c.matrix.row(r) = read_vec(t["matrix"][r], file, name + ".matrix[" + std::to_string(r) + "]");
  if (!t.contains(offset_field)) throw std::runtime_error(file.string() + ": " + name + "." + offset_field + ": missing");
  c.offset = read_vec(t[offset_field], file, name + "." + offset_field);
  if (std::abs(c.matrix.determinant()) < 1e-9) {
    throw std::runtime_error(file.string() + ": " + name + ".matrix: singular");
  }
  return c;
}

}  // namespace

std::vector<CalibrationPoint> accelerometer_points(const DecodedImu& decoded, const std::vector<CalibrationSegment>& segments,
                                                   const AveragingOptions& options) {
  std::vector<CalibrationPoint> points;
  for (const auto& s : segments) {
    if (s.kind != CalibrationSegment::Kind::dwell) continue;
    CalibrationPoint p = average(decoded, decoded.acc_m_s2, s.start_s + options.settle_s,
                                 s.end_s() - options.end_margin_s, options.lag_s);
    p.label = s.label;
    // Still on a face: the specific force is g along the axis that points up (device frame).
    p.imposed = options.gravity_m_s2 * hil::rig::face_up_axis_device(s.face);
    require_samples(p);
    points.push_back(p);
  }
  return points;
}

std::vector<CalibrationPoint> gyroscope_points(const DecodedImu& decoded, const std::vector<CalibrationSegment>& segments,
                                               const AveragingOptions& options) {
  std::vector<CalibrationPoint> points;
  for (const auto& s : segments) {
    double begin = 0, end = 0;
    Eigen::Vector3d imposed = Eigen::Vector3d::Zero();
    if (s.kind == CalibrationSegment::Kind::constant_rate) {
      begin = s.start_s + s.ramp_s + options.settle_s;
      end = s.end_s() - s.ramp_s - options.end_margin_s;
      imposed = s.rate_rad_s * s.axis_device;
    } else if (s.kind == CalibrationSegment::Kind::dwell) {
      begin = s.start_s + options.settle_s;
      end = s.end_s() - options.end_margin_s;
    } else {
      continue;
    }
    if (end <= begin) continue;
    CalibrationPoint p = average(decoded, decoded.gyro_rad_s, begin, end, options.lag_s);
    p.label = s.label;
    p.imposed = imposed;
    require_samples(p);
    points.push_back(p);
  }
  return points;
}

double settle_time_s(double fc_hz, double q) { return 30.0 / (2 * std::numbers::pi * fc_hz / (2 * q)); }

CalibrationResult calibrate(std::vector<CalibrationPoint> accelerometer, std::vector<CalibrationPoint> gyroscope,
                            const CharacteristicsOptions& options) {
  CalibrationResult r;
  r.accelerometer = anchored_fit(accelerometer, "accelerometer calibration (eq. 4)");
  r.gyroscope = anchored_fit(gyroscope, "gyroscope calibration (eq. 5)");
  r.accelerometer_characteristics =
      characterise(accelerometer, r.accelerometer, options.accelerometer_full_scale_m_s2, options.accelerometer_lsb_m_s2);
  r.gyroscope_characteristics =
      characterise(gyroscope, r.gyroscope, options.gyroscope_full_scale_rad_s, options.gyroscope_lsb_rad_s);
  r.accelerometer_points = std::move(accelerometer);
  r.gyroscope_points = std::move(gyroscope);
  return r;
}

nlohmann::json calibration_json(const CalibrationResult& r) {
  return {{"format", "hil calibration v1"},
          {"convention", "calibrated = matrix · nominal + offset, device frame, SI units (m/s², rad/s)"},
          {"accelerometer", triad_json(r.accelerometer, r.accelerometer_characteristics, r.accelerometer_points, "m_s2")},
          {"gyroscope", triad_json(r.gyroscope, r.gyroscope_characteristics, r.gyroscope_points, "rad_s")},
          {"paper",
           {{"section", "III.A"},
            {"crosstalk", "absent"},
            {"nonlinearity_pct_fs", 0.1},
            {"hysteresis_pct_fs", 0.1},
            {"accuracy_pct_fs", 0.3},
            {"resolution_gyroscope_deg_s", 0.04},
            {"resolution_accelerometer_g", 2e-4}}}};
}

void write_calibration_file(const std::filesystem::path& file, const CalibrationResult& result) {
  write_file_atomically(file, calibration_json(result).dump(2) + "\n");
}

LoadedCalibration load_calibration_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot read");
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a number beyond double
    throw std::runtime_error(file.string() + ": not JSON (" + e.what() + ")");
  }
  if (!root.is_object() || root.value("format", "") != "hil calibration v1") {
    throw std::runtime_error(file.string() + ": format: expected \"hil calibration v1\"");
  }
  LoadedCalibration c;
  c.accelerometer = read_triad(root, file, "accelerometer", "offset_m_s2");
  c.gyroscope = read_triad(root, file, "gyroscope", "offset_rad_s");
  return c;
}
}  // namespace hil::harness
