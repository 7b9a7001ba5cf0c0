#include "hil/rig/motion_law.hpp"

#include "hil/rig/shapes.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hil::rig {

namespace {
constexpr double kPi = std::numbers::pi;
}

ShapeSample evaluate_shape(hil::v1::MotionShape shape, double u) {
  switch (shape) {
    case hil::v1::MOTION_SHAPE_ONE_MINUS_COS: {
      // s(u) = (1 - cos 2πu)/2: 0 → 1 → 0 with zero velocity at both ends.
      const double w = 2.0 * kPi;
      const double c = std::cos(w * u), s = std::sin(w * u);
      return {0.5 * (1.0 - c), 0.5 * w * s, 0.5 * w * w * c};
    }
    case hil::v1::MOTION_SHAPE_SINE: return evaluate_law_shape(LawShape::sine, u);
    case hil::v1::MOTION_SHAPE_CYCLOIDAL: return evaluate_law_shape(LawShape::cycloidal, u);
    case hil::v1::MOTION_SHAPE_MINIMUM_JERK: return evaluate_law_shape(LawShape::minimum_jerk, u);
    default:
      throw std::invalid_argument("motion.shape: unsupported shape " + std::to_string(shape));
  }
}

Eigen::Matrix3d rotation_from_ypr(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d axis_vector(hil::v1::Axis axis) {
  switch (axis) {
    case hil::v1::AXIS_X: return Eigen::Vector3d::UnitX();
    case hil::v1::AXIS_Y: return Eigen::Vector3d::UnitY();
    case hil::v1::AXIS_Z: return Eigen::Vector3d::UnitZ();
    default: throw std::invalid_argument("motion.axis: must be x, y or z");
  }
}

MotionLawModel::MotionLawModel(const hil::v1::MotionLaw& law, double gravity_m_s2)
    : law_(law), gravity_m_s2_(0.0, 0.0, -gravity_m_s2) {
  if (!(gravity_m_s2 >= 0.0)) throw std::invalid_argument("gravity_m_s2: must be >= 0");
  initial_rotation_ = rotation_from_ypr(law.initial_roll_rad(), law.initial_pitch_rad(), law.initial_yaw_rad());
  initial_orientation_ = Eigen::Quaterniond(initial_rotation_);
  initial_position_m_ = {law.initial_position_x_m(), law.initial_position_y_m(), law.initial_position_z_m()};
  switch (law.kind()) {
    case hil::v1::MOTION_KIND_STATIC:
      axis_ = Eigen::Vector3d::UnitZ();
      return;
    case hil::v1::MOTION_KIND_ROTATION:
      if (!(law.amplitude_rad() >= 0.0)) throw std::invalid_argument("motion.amplitude: must be >= 0");
      break;
    case hil::v1::MOTION_KIND_TRANSLATION:
      if (!(law.amplitude_m() >= 0.0)) throw std::invalid_argument("motion.amplitude: must be >= 0");
      break;
    default:
      throw std::invalid_argument("motion.law: unknown kind");
  }
  axis_ = axis_vector(law.axis());
  if (!(law.frequency_hz() > 0.0) || !std::isfinite(law.frequency_hz())) {
    throw std::invalid_argument("motion.frequency_hz: must be > 0");
  }
  if (!(law.start_time_s() >= 0.0)) throw std::invalid_argument("motion.start_time_s: must be >= 0");
  evaluate_shape(law.shape(), 0.0);  // validates the shape
}

Kinematics MotionLawModel::at(double t_s) const {
  // Evaluated 10,000 times per simulated second: quaternions throughout, one sincos per trigonometric
  // quantity, no matrices.
  Kinematics k;
  k.position_m = initial_position_m_;
  k.velocity_m_s.setZero();
  k.acceleration_m_s2.setZero();
  k.angular_velocity_rad_s.setZero();
  k.angular_acceleration_rad_s2.setZero();
  k.orientation = initial_orientation_;

  if (law_.kind() != hil::v1::MOTION_KIND_STATIC) {
    const double f = law_.frequency_hz();
    const double cycles = (t_s - law_.start_time_s()) * f;
    // Right-continuous: the law's acceleration starts at start_time_s and stops when its last period ends.
    const bool moving = cycles >= 0.0 && (law_.periods() == 0 || cycles < static_cast<double>(law_.periods()));
    ShapeSample s;  // still: at the start pose (every period ends there)
    if (moving) s = evaluate_shape(law_.shape(), cycles - std::floor(cycles));
    if (law_.kind() == hil::v1::MOTION_KIND_ROTATION) {
      const double a = law_.amplitude_rad();
      const double half_angle = 0.5 * a * s.value;
      const double c = std::cos(half_angle), sn = std::sin(half_angle);
      k.orientation = initial_orientation_ * Eigen::Quaterniond(c, sn * axis_.x(), sn * axis_.y(), sn * axis_.z());
      // A rotation about a device-fixed axis: ω and α in the device frame are along that axis.
      k.angular_velocity_rad_s = (a * f * s.d1) * axis_;
      k.angular_acceleration_rad_s2 = (a * f * f * s.d2) * axis_;
    } else {
      const double a = law_.amplitude_m();
      const Eigen::Vector3d direction_world = initial_rotation_ * axis_;
      k.position_m += a * s.value * direction_world;
      k.velocity_m_s = a * f * s.d1 * direction_world;
      k.acceleration_m_s2 = a * f * f * s.d2 * direction_world;
    }
  }
  k.specific_force_m_s2 = specific_force(k.orientation, k.acceleration_m_s2, gravity_m_s2_);
  return k;
}

}  // namespace hil::rig
