// The rig's part of a run's outputs: the tracking report (achieved truth against the commanded motion)
// and the virtual VICON reference (vicon.csv), both fed with the truth batches as they arrive.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "hil/run/scenario.hpp"
#include "hil/report/csv.hpp"
#include "hil/analysis/pose_comparison.hpp"
#include "hil/rig/truth_source.hpp"
#include "hil/rig/vicon.hpp"

namespace hil::harness {

// Tracking error of the truth against the commanded motion, max and RMS, over the pose grid.
struct TrackingError {
  double angle_max_rad = 0, angle_sum_sq = 0, position_max_m = 0, position_sum_sq = 0;
  uint64_t samples = 0;
  void add(double angle_rad, double position_m);
  nlohmann::json to_json() const;
};

class RigOutputs {
 public:
  // vicon_csv empty: no file (the figures are still computed when the scenario asks for VICON).
  RigOutputs(const Scenario& scenario, const std::filesystem::path& vicon_csv);
  // Every sample of the batch's pose grid.
  void record(const hil::v1::RigStateBatch& batch);
  void close();
  // summary["rig"], and summary["vicon"] when VICON is on.
  void report(nlohmann::json& summary) const;
  // The VICON's reconstructed poses at the rig times of its frames (empty without VICON): the reference
  // the reconstruction is compared with, as in the paper's clinical validation (II.D).
  const std::vector<TruthPose>& vicon_poses() const { return vicon_poses_; }

 private:
  const Scenario& scenario_;
  std::unique_ptr<hil::rig::TruthSource> commanded_;
  TrackingError tracking_;
  std::optional<hil::rig::ViconReference> vicon_;
  CsvWriter vicon_csv_;
  TrackingError vicon_error_;  // reconstructed VICON pose against the truth
  uint64_t vicon_frames_ = 0;
  std::vector<TruthPose> vicon_poses_;
  double vicon_fit_rms_max_m_ = 0;
};

}  // namespace hil::harness
