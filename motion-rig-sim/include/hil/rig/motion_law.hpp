// Analytic motion laws with exact kinematics (closed-form derivatives, no numerical differentiation).
// Frames: world z up, gravity (0, 0, -g); the device frame is rotated by R (device -> world).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "hil/v1/frames.pb.h"

namespace hil::rig {

struct Kinematics {
  Eigen::Vector3d position_m;                    // device origin, world frame
  Eigen::Quaterniond orientation;                // device -> world
  Eigen::Vector3d velocity_m_s;                  // world frame
  Eigen::Vector3d acceleration_m_s2;             // world frame
  Eigen::Vector3d angular_velocity_rad_s;        // device frame
  Eigen::Vector3d angular_acceleration_rad_s2;   // device frame
  Eigen::Vector3d specific_force_m_s2;           // device frame: R^T (a - g)
};

// What an ideal accelerometer triad measures, R^T (a - g), in the device frame: every truth source's.
inline Eigen::Vector3d specific_force(const Eigen::Quaterniond& device_to_world, const Eigen::Vector3d& acceleration,
                                      const Eigen::Vector3d& gravity) {
  return device_to_world.conjugate() * (acceleration - gravity);
}

// Normalised rest-to-rest shape over one period u in [0, 1]: value, d/du, d²/du².
struct ShapeSample {
  double value = 0, d1 = 0, d2 = 0;
};
ShapeSample evaluate_shape(hil::v1::MotionShape shape, double u);

// Yaw-pitch-roll (Z-Y-X): R = Rz(yaw) Ry(pitch) Rx(roll). docs/motion-rig.md derives it.
Eigen::Matrix3d rotation_from_ypr(double roll_rad, double pitch_rad, double yaw_rad);

class MotionLawModel {
 public:
  // Throws std::invalid_argument naming the field when the law is not well-formed.
  MotionLawModel(const hil::v1::MotionLaw& law, double gravity_m_s2);
  Kinematics at(double t_s) const;

 private:
  hil::v1::MotionLaw law_;
  Eigen::Vector3d gravity_m_s2_;
  Eigen::Matrix3d initial_rotation_;
  Eigen::Quaterniond initial_orientation_;
  Eigen::Vector3d initial_position_m_;
  Eigen::Vector3d axis_;  // unit vector in the device frame
};

Eigen::Vector3d axis_vector(hil::v1::Axis axis);

}  // namespace hil::rig
