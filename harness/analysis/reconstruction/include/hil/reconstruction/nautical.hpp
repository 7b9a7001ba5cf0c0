// Nautical (yaw-pitch-roll, Z-Y-X) angles and rotation matrices: the paper's eq. 2, derived.
//
// R maps device to world (z up) and is R = Rz(ψ)·Ry(θ)·Rx(ϕ):
//
//       | cψ·cθ   cψ·sθ·sϕ − sψ·cϕ   cψ·sθ·cϕ + sψ·sϕ |
//   R = | sψ·cθ   sψ·sθ·sϕ + cψ·cϕ   sψ·sθ·cϕ − cψ·sϕ |
//       | −sθ     cθ·sϕ              cθ·cϕ            |
//
// so θ = asin(−R31), ϕ = atan2(R32, R33), ψ = atan2(R21, R11). The printed eq. 2 has "sin(θ) sin" in
// entry (3,1); the derivation above gives −sin θ there (docs/reconstruction.md). At gimbal lock
// (|R31| = 1) only ψ ∓ ϕ is defined: ϕ is set to 0 and ψ taken from the upper-right block.
#pragma once

#include <Eigen/Dense>

namespace hil::reconstruction {

struct NauticalAngles {
  double roll_rad = 0;   // ϕ, about device x
  double pitch_rad = 0;  // θ, about y; positive turns device x towards −z (down)
  double yaw_rad = 0;    // ψ, about world z
};

Eigen::Matrix3d rotation_from_nautical(const NauticalAngles& angles);
NauticalAngles nautical_from_rotation(const Eigen::Matrix3d& rotation);

// The angle of the rotation that takes `a` to `b` (geodesic distance on SO(3)), in [0, π]; robust for
// small angles (uses atan2 of the axis part and the trace part rather than acos of the trace).
double rotation_angle_between_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace hil::reconstruction
