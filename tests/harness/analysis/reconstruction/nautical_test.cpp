#include "hil/reconstruction/nautical.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace hil::reconstruction {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Nautical, MatrixIsTheProductOfElementaryRotations) {
  const NauticalAngles a{0.3, -0.7, 2.1};
  const Eigen::Matrix3d r = rotation_from_nautical(a);
  const double cr = std::cos(a.roll_rad), sr = std::sin(a.roll_rad);
  const double cp = std::cos(a.pitch_rad), sp = std::sin(a.pitch_rad);
  const double cy = std::cos(a.yaw_rad), sy = std::sin(a.yaw_rad);
  Eigen::Matrix3d expected;  // the matrix written out in nautical.hpp (eq. 2 derived)
  expected << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,          //
      -sp, cp * sr, cp * cr;
  EXPECT_LT((r - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Nautical, PositivePitchTurnsDeviceXDown) {
  const Eigen::Matrix3d r = rotation_from_nautical({0, 0.2, 0});
  EXPECT_LT((r * Eigen::Vector3d::UnitX()).z(), 0);
}

TEST(Nautical, RoundTripsAcrossTheWholeRange) {
  double worst = 0;
  for (double roll = -kPi + 0.01; roll < kPi; roll += 0.25) {
    for (double pitch = -kPi / 2 + 1e-6; pitch < kPi / 2; pitch += 0.1) {
      for (double yaw = -kPi + 0.01; yaw < kPi; yaw += 0.25) {
        const NauticalAngles back = nautical_from_rotation(rotation_from_nautical({roll, pitch, yaw}));
        // Near the poles roll and yaw are ill-conditioned (only ψ ∓ ϕ is defined there): compare the
        // angles away from them and the matrices everywhere.
        if (std::abs(pitch) < 89 * kPi / 180) {
          worst = std::max({worst, std::abs(back.roll_rad - roll), std::abs(back.pitch_rad - pitch),
                            std::abs(back.yaw_rad - yaw)});
        }
        EXPECT_LT((rotation_from_nautical(back) - rotation_from_nautical({roll, pitch, yaw})).cwiseAbs().maxCoeff(),
                  1e-9);
      }
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Nautical, GimbalLockGivesAnEquivalentRotation) {
  for (double pitch : {kPi / 2, -kPi / 2}) {
    for (double roll : {-1.0, 0.0, 0.4}) {
      for (double yaw : {-2.0, 0.0, 1.3}) {
        const Eigen::Matrix3d r = rotation_from_nautical({roll, pitch, yaw});
        const NauticalAngles back = nautical_from_rotation(r);
        EXPECT_DOUBLE_EQ(back.roll_rad, 0.0);
        EXPECT_NEAR(back.pitch_rad, pitch, 1e-7);
        EXPECT_LT((rotation_from_nautical(back) - r).cwiseAbs().maxCoeff(), 1e-7);
      }
    }
  }
}

TEST(Nautical, AngleBetweenRotations) {
  const Eigen::Matrix3d a = rotation_from_nautical({0.1, 0.2, 0.3});
  for (double angle : {1e-9, 1e-4, 0.5, 3.0}) {
    const Eigen::Matrix3d b = a * Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotation_angle_between_rad(a, b), angle, 1e-15 + 1e-12 * angle);
  }
  EXPECT_EQ(rotation_angle_between_rad(a, a), 0.0);
}

}  // namespace
}  // namespace hil::reconstruction
