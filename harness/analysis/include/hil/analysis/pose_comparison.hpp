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
#include "hil/reconstruction/calibration_fit.hpp"
#include "hil/reconstruction/reconstruction.hpp"

namespace hil::harness {

struct TruthPose {
  double t_s = 0;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // device → world
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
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

struct PoseComparison {
  std::vector<double> t_s;  // motion instants (decoded time − lag)
  std::vector<hil::reconstruction::PoseSample> estimated;
  std::vector<TruthPose> truth;           // interpolated at t_s
  std::vector<double> angle_error_deg;    // geodesic angle between estimated and true orientation
  std::vector<Eigen::Vector3d> nautical_error_deg;  // roll, pitch, yaw (wrapped to ±180)
  std::vector<double> displacement_error_m;         // |p_est − p_true|
  nlohmann::json summary;                           // "pose" in summary.json
};

// Throws std::invalid_argument when there is too little to compare (fewer than two scans or no truth).
PoseComparison compare_pose(const DecodedImu& decoded, const std::vector<TruthPose>& truth,
                            const PoseComparisonOptions& options);

// Writes pose.csv. `stop_requested`, polled every few thousand rows, abandons it: the file is removed and
// hil::reconstruction::ReconstructionInterrupted thrown (no half-written file is left).
void write_pose_csv(const std::filesystem::path& file, const PoseComparison& comparison,
                    const std::function<bool()>& stop_requested = {});
// Reconstructed against true trajectories (angles, positions) and the errors over time.
void write_pose_plot(const std::filesystem::path& svg, const std::string& title, const PoseComparison& comparison);

}  // namespace hil::harness
