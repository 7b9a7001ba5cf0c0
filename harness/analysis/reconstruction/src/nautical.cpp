#include "hil/reconstruction/nautical.hpp"

#include <algorithm>
#include <cmath>

namespace hil::reconstruction {

Eigen::Matrix3d rotation_from_nautical(const NauticalAngles& angles) {
  return (Eigen::AngleAxisd(angles.yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(angles.pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angles.roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

NauticalAngles nautical_from_rotation(const Eigen::Matrix3d& r) {
  NauticalAngles angles;
  const double sin_pitch = std::clamp(-r(2, 0), -1.0, 1.0);
  // cos θ from the two entries beside R31: better conditioned near ±90° than sqrt(1 − sin²θ).
  const double cos_pitch = std::hypot(r(2, 1), r(2, 2));
  angles.pitch_rad = std::atan2(sin_pitch, cos_pitch);
  constexpr double kGimbalLockCos = 1e-12;
  if (cos_pitch > kGimbalLockCos) {
    angles.roll_rad = std::atan2(r(2, 1), r(2, 2));
    angles.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  } else {
    // θ = ±90°: R12 = sθ·sϕ·cψ − sψ·cϕ and R22 = sθ·sϕ·sψ + cψ·cϕ; with ϕ = 0 they are −sψ and cψ.
    angles.roll_rad = 0;
    angles.yaw_rad = std::atan2(-r(0, 1), r(1, 1));
  }
  return angles;
}

double rotation_angle_between_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d d = a.transpose() * b;
  // For a rotation by φ: trace = 1 + 2 cos φ and the skew part's vector has norm sin φ.
  const Eigen::Vector3d axis_sin(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1));
  return std::atan2(0.5 * axis_sin.norm(), 0.5 * (d.trace() - 1.0));
}

}  // namespace hil::reconstruction
