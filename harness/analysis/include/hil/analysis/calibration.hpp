// Calibration from data that went through the whole loop (paper section II.D) and the channel
// characteristics of section III.A.
//
// The rig's calibration schedules (hil/rig/calibration_motions.hpp) say what was imposed when: the six
// static faces (specific force g·(up axis) in the device frame) and constant rates about each device axis
// in six mountings. The decoded scans, shifted back by the chains' group delay, are averaged over each
// dwell and each rate plateau (minus a settling margin at both ends); the averages against the imposed
// values give C_A and C_RG by eq. 4 and 5, each with an offset term.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "hil/analysis/pose_comparison.hpp"
#include "hil/reconstruction/calibration_fit.hpp"
#include "hil/rig/calibration_motions.hpp"

namespace hil::harness {

// One averaged window: what was imposed, what the unit measured (nominal units), its spread.
struct CalibrationPoint {
  std::string label;
  double t_begin_s = 0, t_end_s = 0;      // the averaged window, motion time
  Eigen::Vector3d imposed = Eigen::Vector3d::Zero();
  Eigen::Vector3d measured_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d measured_sd = Eigen::Vector3d::Zero();
  size_t samples = 0;
};

struct AveragingOptions {
  double lag_s = 0;            // the chains' group delay: decoded time − lag = motion time
  // Dropped after each change of motion: the chains' transient must be gone, not just small. An undithered
  // channel whose still input sits on a code threshold (the ideal unit at zero rate) flips its code on a
  // tail of any size, so the default is the time for the 14-Hz Butterworth's tail to fall by e^-30
  // (settle_time_s below), about 0.49 s, not the ~0.1 s it takes to fall below one LSB.
  double settle_s = 0.49;
  // Dropped before the next change: the decoded scans are shifted by lag_s, so a margin above it keeps the
  // next motion's start out of the window.
  double end_margin_s = 0.05;
  double gravity_m_s2 = 9.80665;
};

// The time for a second-order low-pass (cut-off fc_hz, quality q) to bring its transient down by e^-30:
// 30 / (ζ·ωn) with ζ·ωn = 2π·fc / (2q). A tail of a few mV then lies below a double's resolution near the
// ADC's mid scale, so a still, undithered channel reads exactly its still code.
double settle_time_s(double fc_hz, double q);

// Accelerometer points: one per dwell segment (imposed = g·up axis, device frame).
std::vector<CalibrationPoint> accelerometer_points(const DecodedImu& decoded,
                                                   const std::vector<hil::rig::CalibrationSegment>& segments,
                                                   const AveragingOptions& options);
// Gyro points: one per constant-rate plateau (imposed = rate·axis) and one per dwell (imposed 0).
std::vector<CalibrationPoint> gyroscope_points(const DecodedImu& decoded,
                                               const std::vector<hil::rig::CalibrationSegment>& segments,
                                               const AveragingOptions& options);

// Channel characteristics (III.A) of one triad, all in % of full scale unless said otherwise.
struct TriadCharacteristics {
  double full_scale = 0;                              // the unit's range (2 g, 300 deg/s), in SI units
  Eigen::Vector3d accuracy_pct_fs = Eigen::Vector3d::Zero();  // max |calibrated − imposed| on the axis
  Eigen::Vector3d nonlinearity_pct_fs = Eigen::Vector3d::Zero();  // max deviation from the per-axis best line
  Eigen::Vector3d hysteresis_pct_fs = Eigen::Vector3d::Zero();    // max |up − down| at the same imposed value
  Eigen::Vector3d crosstalk_raw_pct_fs = Eigen::Vector3d::Zero();  // off-axis response before calibration
  Eigen::Vector3d crosstalk_pct_fs = Eigen::Vector3d::Zero();      // ... and after
  Eigen::Vector3d resolution = Eigen::Vector3d::Zero();  // max(1 LSB, one-sample SD at rest), SI units
};

struct CalibrationResult {
  hil::reconstruction::CalibrationFit accelerometer;
  hil::reconstruction::CalibrationFit gyroscope;
  std::vector<CalibrationPoint> accelerometer_points, gyroscope_points;
  TriadCharacteristics accelerometer_characteristics, gyroscope_characteristics;
};

struct CharacteristicsOptions {
  double accelerometer_full_scale_m_s2 = 2 * 9.80665;  // ±2 g (PAPER_NOTES: ADXL range)
  double gyroscope_full_scale_rad_s = 300 * 3.14159265358979323846 / 180;  // ±300 deg/s (ENC-03J)
  Eigen::Vector3d accelerometer_lsb_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyroscope_lsb_rad_s = Eigen::Vector3d::Zero();
};

// Fits both triads (with offsets) and computes their characteristics. Each offset is anchored at the
// unit's zero-input reading: per channel, the mean over the windows where its imposed input is zero (the
// still windows and the rates about other axes for a gyro, the four faces across it for an accelerometer,
// where the ± pairs cancel any misalignment); the matrix is then eq. 4/5's least squares on the readings
// minus that zero reading. A free offset term would instead absorb the undithered quantiser's staircase
// at the other points and leave a residual at rest. Throws std::invalid_argument
// (naming the triad) when the points do not determine the fit.
CalibrationResult calibrate(std::vector<CalibrationPoint> accelerometer, std::vector<CalibrationPoint> gyroscope,
                            const CharacteristicsOptions& options);

// calibration.json: the two matrices and offsets (the file `reconstruction: calibration:` names), with the
// fits' residuals and the characteristics beside the paper's figures.
nlohmann::json calibration_json(const CalibrationResult& result);
void write_calibration_file(const std::filesystem::path& file, const CalibrationResult& result);

struct LoadedCalibration {
  hil::reconstruction::TriadCalibration accelerometer, gyroscope;
};
// Throws std::runtime_error naming the file and the missing or malformed field.
LoadedCalibration load_calibration_file(const std::filesystem::path& file);

}  // namespace hil::harness
