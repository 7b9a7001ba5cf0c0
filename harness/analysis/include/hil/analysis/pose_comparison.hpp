// Every run's science check (paper section II.A, issue of the reconstruction): the decoded, calibrated
// ω and a′ go through the reconstruction, and the reconstructed pose is compared with the rig's truth.
//
// Time alignment: every chain's 14 Hz Butterworth delays the signal by its group delay τ = 1/(Q·ω0)
// (16.1 ms, docs/analog-chain.md). A decoded scan at device time t is taken as the motion at t − τ, so
// the reconstruction runs on the shifted instants and is compared with the truth there. The initial state
// is the truth's pose at the first shifted instant, at rest (every law of the rig starts still).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "hil/radio/decoded_imu.hpp"
#include "hil/report/csv.hpp"
#include "hil/report/plot.hpp"
#include "hil/report/spill_file.hpp"
#include "hil/reconstruction/calibration_fit.hpp"
#include "hil/reconstruction/reconstruction.hpp"

namespace hil::harness {

struct TruthPose {
  double t_s = 0;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // device → world
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

// The reference poses in time order, by index: held (the VICON's frames) or spilled to disk (the rig's
// truth at 1 kHz, the largest stream of a long run).
class TruthPoses {
 public:
  virtual ~TruthPoses() = default;
  virtual size_t size() const = 0;
  virtual TruthPose at(size_t i) const = 0;
  // The first pose after t_s (size() when none), as std::upper_bound by time; searched from `hint`.
  virtual size_t upper_bound(double t_s, size_t hint) const = 0;
};

class HeldTruthPoses : public TruthPoses {
 public:
  explicit HeldTruthPoses(const std::vector<TruthPose>& poses) : poses_(poses) {}
  size_t size() const override { return poses_.size(); }
  TruthPose at(size_t i) const override { return poses_[i]; }
  size_t upper_bound(double t_s, size_t hint) const override;

 private:
  const std::vector<TruthPose>& poses_;
};

// Poses appended in time order to a scratch file (SpillFile): O(1) memory whatever the run's length.
class SpilledTruthPoses : public TruthPoses {
 public:
  SpilledTruthPoses() : file_(8) {}
  void append(const TruthPose& pose);
  size_t size() const override { return file_.size(); }
  TruthPose at(size_t i) const override;
  size_t upper_bound(double t_s, size_t hint) const override { return file_.upper_bound(t_s, 0, hint); }

 private:
  SpillFile file_;
};

struct PoseComparisonOptions {
  double lag_s = 0;  // the chains' group delay
  double gravity_m_s2 = 9.80665;
  hil::reconstruction::TriadCalibration accelerometer;  // identity: the nominal conversion only
  hil::reconstruction::TriadCalibration gyroscope;
  std::string calibration_source = "nominal";  // named in summary.json
  hil::reconstruction::ReconstructionOptions reconstruction;
  // Also the candidate definitions of the paper's displacement figure (displacement_candidates.hpp):
  // one more reconstruction.
  bool displacement_candidates = false;
};

// One compared instant: the reconstructed pose, the truth interpolated there, and the errors.
struct ComparedPose {
  const hil::reconstruction::PoseSample& estimated;  // its t_s is the motion instant (decoded time − lag)
  const TruthPose& truth;
  hil::reconstruction::NauticalAngles true_angles;
  double angle_error_deg = 0;          // geodesic angle between estimated and true orientation
  Eigen::Vector3d nautical_error_deg;  // roll, pitch, yaw (wrapped to ±180)
  double displacement_error_m = 0;     // |p_est − p_true|
};

// The decoded scans: calls its argument once per scan, in time order (Receiver::for_each_decoded_scan).
using DecodedScans = std::function<void(const DecodedScanVisitor&)>;

// Reconstructs the pose from the decoded scans and compares it with `truth` at every instant, in time
// order; each compared instant goes to `on_pose` as it is computed (nothing is kept). The calibrated
// record and its spline are kept in scratch files (SpillFile), so memory does not grow with the run's
// length. Returns "pose" of summary.json. Throws std::invalid_argument when there is too little to
// compare (fewer than two scans or no truth), and what the reconstruction throws.
nlohmann::json compare_pose(const DecodedScans& scans, const TruthPoses& truth, const PoseComparisonOptions& options,
                            const std::function<void(const ComparedPose&)>& on_pose = {});

// pose.csv and pose.svg, fed with the compared instants as they come: the CSV row by row, the plot
// through bounded decimators (a long run's plot costs what a short one's does).
class PoseOutputs {
 public:
  // pose_csv empty: the plot only; without `plot`, no plot (nothing is decimated).
  explicit PoseOutputs(const std::filesystem::path& pose_csv, bool plot = true);
  void add(const ComparedPose& pose);
  // Closes pose.csv (throws when a write failed).
  void close_csv();
  // Removes pose.csv: a comparison that did not reach its end leaves no half-written file.
  void abandon_csv();
  // Reconstructed against true trajectories (angles, positions) and the errors over time.
  void write_plot(const std::filesystem::path& svg, const std::string& title) const;

 private:
  std::filesystem::path csv_file_;
  CsvWriter csv_;
  bool plot_ = true;
  // Per axis: truth and reconstructed angle, truth and reconstructed position; then the two errors.
  std::vector<SeriesDecimator> angle_truth_, angle_estimated_, position_truth_, position_estimated_;
  SeriesDecimator angle_error_, displacement_error_;
};

}  // namespace hil::harness
