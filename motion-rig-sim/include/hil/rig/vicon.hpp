// A virtual stereophotogrammetric reference (VICON, paper II.D): three markers at known positions on
// the unit, sampled at 1000 Hz with Gaussian noise on each coordinate, and the reference pose rebuilt
// from the three noisy markers by a least-squares rigid fit (Kabsch, SVD with Eigen).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "hil/device/rng.hpp"

namespace hil::rig {

struct RigidPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();            // device origin, world frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // device -> world
};

struct ViconOptions {
  // Marker positions in the device frame. Defaults: a rigid marker cluster fixed on the unit with
  // 0.15 m arms (assumption; a 4 x 5 cm unit alone cannot hold the paper's 1e-2 deg, see docs).
  std::array<Eigen::Vector3d, 3> markers_device_m = {Eigen::Vector3d(0.15, 0.0, 0.02),
                                                     Eigen::Vector3d(0.0, 0.15, 0.02),
                                                     Eigen::Vector3d(-0.10, -0.10, 0.02)};
  double sample_rate_hz = 1000.0;        // paper II.D
  double marker_noise_sd_m = 5e-6;       // per coordinate; from the orientation budget (docs)
  std::int64_t trigger_offset_ns = 0;    // VICON clock minus rig clock at the trigger
  std::uint64_t seed = 1;
  std::uint64_t stream = 0x5649434FULL;  // "VICO"
};

struct ViconFrame {
  std::int64_t t_ns = 0;  // VICON sample time on the VICON clock (k / rate)
  std::array<Eigen::Vector3d, 3> markers_world_m;
  RigidPose pose;         // reconstructed from the noisy markers
  double fit_rms_m = 0;   // marker residual of the rigid fit
};

// The rigid transform (R, p) minimising Σ |R·device_k + p − world_k|², with det R = +1.
RigidPose reconstruct_pose(const std::array<Eigen::Vector3d, 3>& markers_device_m,
                           const std::array<Eigen::Vector3d, 3>& markers_world_m, double* fit_rms_m = nullptr);

class ViconReference {
 public:
  // Throws std::invalid_argument naming the field (collinear or coincident markers, rate, noise).
  explicit ViconReference(const ViconOptions& options = {});

  // VICON frame k is taken at VICON time k/rate, i.e. rig time k/rate − trigger_offset.
  std::int64_t rig_time_ns(std::int64_t frame_index) const;
  ViconFrame sample(std::int64_t frame_index, const RigidPose& truth_at_rig_time);
  // Every frame whose rig time lies in [t0_ns, t1_ns].
  std::vector<ViconFrame> record(const std::function<RigidPose(std::int64_t rig_t_ns)>& truth, std::int64_t t0_ns,
                                 std::int64_t t1_ns);
  const ViconOptions& options() const { return options_; }

 private:
  ViconOptions options_;
  hil::device::Rng rng_;
  std::int64_t period_ns_;
};

}  // namespace hil::rig
