// Calibration motions of the paper (II.D) as schedules of segments that evaluate to Kinematics:
//  - the six static faces: each device axis up, then down, 6 s still on each, smooth turns in between;
//  - constant rates 10..60 deg/s in both directions about each device axis, in six mounting
//    orientations (each axis up and down on a vertical turntable axis), with smooth ramps in and out.
// The device origin stays on the rotation axis: only its orientation moves.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "hil/rig/motion_law.hpp"

namespace hil::rig {

// A device axis pointing up (world +z): +x, -x, +y, -y, +z, -z.
enum class Face { x_up, x_down, y_up, y_down, z_up, z_down };
const char* face_name(Face face);
// The device's unit axis that points up in this face (device frame), e.g. (0, 0, -1) for z_down.
Eigen::Vector3d face_up_axis_device(Face face);
// Orientation (device -> world) of the face: R·face_up_axis_device = +z; z_up is the identity.
Eigen::Quaterniond face_orientation(Face face);
// The six faces in schedule order: z_up, z_down, x_up, x_down, y_up, y_down.
std::vector<Face> all_faces();

struct CalibrationSegment {
  enum class Kind { dwell, turn, constant_rate };
  Kind kind = Kind::dwell;
  double start_s = 0;
  double duration_s = 0;
  Eigen::Quaterniond start_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d axis_device = Eigen::Vector3d::UnitZ();  // unit, device frame
  double turn_angle_rad = 0;   // turn: total angle (minimum-jerk profile)
  double rate_rad_s = 0;       // constant_rate: signed plateau rate about axis_device
  double ramp_s = 0;           // constant_rate: minimum-jerk ramp in and out
  Face face = Face::z_up;      // dwell: the face held; constant_rate: the mounting orientation
  std::string label;

  double end_s() const { return start_s + duration_s; }
};

struct StaticFacesOptions {
  double dwell_s = 6.0;        // paper II.D: outputs averaged over 6 s
  double turn_s = 2.0;         // between faces (assumption: a manual or motorised flip in about 2 s)
  double gravity_m_s2 = 9.80665;
  std::vector<Face> faces = all_faces();
};

struct ConstantRateOptions {
  std::vector<double> rates_deg_s = {10, 20, 30, 40, 50, 60};  // paper II.D: 10 to 60 deg/s
  double plateau_s = 6.0;      // at constant rate (assumption: long enough to average as the faces)
  double ramp_s = 1.0;         // minimum-jerk ramp into and out of each plateau
  double rest_s = 1.0;         // still between runs
  double turn_s = 2.0;         // remounting turn between orientations
  double gravity_m_s2 = 9.80665;
  std::vector<Face> mountings = all_faces();  // the turntable axis is vertical, along the face's up axis
};

class CalibrationSchedule {
 public:
  // Throw std::invalid_argument naming the field (e.g. "calibration.dwell_s: must be > 0").
  static CalibrationSchedule static_faces(const StaticFacesOptions& options = {});
  static CalibrationSchedule constant_rates(const ConstantRateOptions& options = {});

  // Still at the first pose before 0, at the last pose after the end.
  Kinematics at(double t_s) const;
  double duration_s() const;
  const std::vector<CalibrationSegment>& segments() const { return segments_; }
  // The segment active at t_s (the last one after the end).
  const CalibrationSegment& segment_at(double t_s) const;

 private:
  CalibrationSchedule(std::vector<CalibrationSegment> segments, double gravity_m_s2);
  std::vector<CalibrationSegment> segments_;
  Eigen::Vector3d gravity_m_s2_;
};

}  // namespace hil::rig
