#include "hil/rig/vicon.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::rig {

RigidPose reconstruct_pose(const std::array<Eigen::Vector3d, 3>& d, const std::array<Eigen::Vector3d, 3>& w,
                           double* fit_rms_m) {
  const Eigen::Vector3d cd = (d[0] + d[1] + d[2]) / 3.0;
  const Eigen::Vector3d cw = (w[0] + w[1] + w[2]) / 3.0;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) h += (d[k] - cd) * (w[k] - cw).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Kabsch: R = V·diag(1, 1, sign det(V Uᵀ))·Uᵀ keeps a proper rotation.
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  correction(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * correction * svd.matrixU().transpose();
  RigidPose pose;
  pose.orientation = Eigen::Quaterniond(r).normalized();
  pose.position_m = cw - r * cd;
  if (fit_rms_m != nullptr) {
    double ss = 0;
    for (int k = 0; k < 3; ++k) ss += (r * d[k] + pose.position_m - w[k]).squaredNorm();
    *fit_rms_m = std::sqrt(ss / 3.0);
  }
  return pose;
}

ViconReference::ViconReference(const ViconOptions& options)
    : options_(options), rng_(hil::device::Rng::for_stream(options.seed, options.stream)) {
  const auto& m = options.markers_device_m;
  for (int k = 0; k < 3; ++k) {
    if (!m[k].allFinite()) {
      throw std::invalid_argument("vicon.markers_device_m[" + std::to_string(k) + "]: must be finite");
    }
  }
  // Non-collinear, with a triangle large enough to carry an orientation (area > 1 cm²).
  const double twice_area_m2 = (m[1] - m[0]).cross(m[2] - m[0]).norm();
  if (!(twice_area_m2 > 2e-4)) {
    throw std::invalid_argument("vicon.markers_device_m: markers are collinear or too close (triangle area " +
                                std::to_string(0.5 * twice_area_m2) + " m², need > 1e-4)");
  }
  if (!(options.sample_rate_hz > 0.0) || !std::isfinite(options.sample_rate_hz)) {
    throw std::invalid_argument("vicon.sample_rate_hz: must be > 0");
  }
  const double period = 1e9 / options.sample_rate_hz;
  if (std::abs(period - std::round(period)) > 1e-6) {
    throw std::invalid_argument("vicon.sample_rate_hz: must give a whole number of nanoseconds per frame");
  }
  period_ns_ = static_cast<std::int64_t>(std::llround(period));
  if (!(options.marker_noise_sd_m >= 0.0) || !std::isfinite(options.marker_noise_sd_m)) {
    throw std::invalid_argument("vicon.marker_noise_sd_m: must be >= 0");
  }
}

std::int64_t ViconReference::rig_time_ns(std::int64_t frame_index) const {
  return frame_index * period_ns_ - options_.trigger_offset_ns;
}

ViconFrame ViconReference::sample(std::int64_t frame_index, const RigidPose& truth) {
  ViconFrame f;
  f.t_ns = frame_index * period_ns_;
  const Eigen::Matrix3d r = truth.orientation.normalized().toRotationMatrix();
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d noise(rng_.normal(), rng_.normal(), rng_.normal());
    f.markers_world_m[k] = r * options_.markers_device_m[k] + truth.position_m + options_.marker_noise_sd_m * noise;
  }
  f.pose = reconstruct_pose(options_.markers_device_m, f.markers_world_m, &f.fit_rms_m);
  return f;
}

std::vector<ViconFrame> ViconReference::record(const std::function<RigidPose(std::int64_t)>& truth,
                                               std::int64_t t0_ns, std::int64_t t1_ns) {
  std::vector<ViconFrame> out;
  // First frame whose rig time is >= t0.
  const std::int64_t shifted = t0_ns + options_.trigger_offset_ns;
  std::int64_t k = shifted >= 0 ? (shifted + period_ns_ - 1) / period_ns_ : -((-shifted) / period_ns_);
  for (; rig_time_ns(k) <= t1_ns; ++k) out.push_back(sample(k, truth(rig_time_ns(k))));
  return out;
}

}  // namespace hil::rig
