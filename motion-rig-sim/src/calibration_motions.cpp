#include "hil/rig/calibration_motions.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hil/rig/shapes.hpp"

namespace hil::rig {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;

void require(bool ok, const std::string& field, const char* rule) {
  if (!ok) throw std::invalid_argument("calibration." + field + ": " + rule);
}
bool positive(double x) { return x > 0.0 && std::isfinite(x); }

// The smallest rotation taking orientation a to b, expressed about a device-fixed axis of a.
CalibrationSegment turn_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double start_s,
                                double duration_s, const std::string& label) {
  CalibrationSegment s;
  s.kind = CalibrationSegment::Kind::turn;
  s.start_s = start_s;
  s.duration_s = duration_s;
  s.start_orientation = a;
  const Eigen::AngleAxisd relative(a.conjugate() * b);
  s.turn_angle_rad = relative.angle();
  s.axis_device = s.turn_angle_rad > 0.0 ? relative.axis() : Eigen::Vector3d::UnitZ();
  s.label = label;
  return s;
}

void check_gravity(double g) { require(g >= 0.0 && std::isfinite(g), "gravity_m_s2", "must be >= 0"); }
}  // namespace

const char* face_name(Face face) {
  switch (face) {
    case Face::x_up: return "x_up";
    case Face::x_down: return "x_down";
    case Face::y_up: return "y_up";
    case Face::y_down: return "y_down";
    case Face::z_up: return "z_up";
    case Face::z_down: return "z_down";
  }
  return "unknown";
}

Eigen::Vector3d face_up_axis_device(Face face) {
  switch (face) {
    case Face::x_up: return Eigen::Vector3d::UnitX();
    case Face::x_down: return -Eigen::Vector3d::UnitX();
    case Face::y_up: return Eigen::Vector3d::UnitY();
    case Face::y_down: return -Eigen::Vector3d::UnitY();
    case Face::z_up: return Eigen::Vector3d::UnitZ();
    case Face::z_down: return -Eigen::Vector3d::UnitZ();
  }
  throw std::invalid_argument("calibration.face: unknown face");
}

Eigen::Quaterniond face_orientation(Face face) {
  // Quarter and half turns about world x and y (docs/motion-rig.md: x up is a pitch of -90 deg).
  switch (face) {
    case Face::z_up: return Eigen::Quaterniond::Identity();
    case Face::z_down: return Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
    case Face::x_up: return Eigen::Quaterniond(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()));
    case Face::x_down: return Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()));
    case Face::y_up: return Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()));
    case Face::y_down: return Eigen::Quaterniond(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()));
  }
  throw std::invalid_argument("calibration.face: unknown face");
}

std::vector<Face> all_faces() {
  return {Face::z_up, Face::z_down, Face::x_up, Face::x_down, Face::y_up, Face::y_down};
}

CalibrationSchedule::CalibrationSchedule(std::vector<CalibrationSegment> segments, double gravity_m_s2)
    : segments_(std::move(segments)), gravity_m_s2_(0.0, 0.0, -gravity_m_s2) {}

CalibrationSchedule CalibrationSchedule::static_faces(const StaticFacesOptions& o) {
  require(positive(o.dwell_s), "dwell_s", "must be > 0");
  require(positive(o.turn_s), "turn_s", "must be > 0");
  require(!o.faces.empty(), "faces", "must not be empty");
  check_gravity(o.gravity_m_s2);
  std::vector<CalibrationSegment> segs;
  double t = 0.0;
  for (std::size_t k = 0; k < o.faces.size(); ++k) {
    const Face face = o.faces[k];
    const Eigen::Quaterniond q = face_orientation(face);
    if (k > 0) {
      segs.push_back(turn_between(segs.back().start_orientation, q, t, o.turn_s,
                                  std::string("turn to ") + face_name(face)));
      t += o.turn_s;
    }
    CalibrationSegment d;
    d.kind = CalibrationSegment::Kind::dwell;
    d.start_s = t;
    d.duration_s = o.dwell_s;
    d.start_orientation = q;
    d.face = face;
    d.label = std::string("dwell ") + face_name(face);
    segs.push_back(d);
    t += o.dwell_s;
  }
  return CalibrationSchedule(std::move(segs), o.gravity_m_s2);
}

CalibrationSchedule CalibrationSchedule::constant_rates(const ConstantRateOptions& o) {
  require(!o.rates_deg_s.empty(), "rates_deg_s", "must not be empty");
  for (std::size_t k = 0; k < o.rates_deg_s.size(); ++k) {
    require(positive(o.rates_deg_s[k]), "rates_deg_s[" + std::to_string(k) + "]", "must be > 0 (both directions are run)");
  }
  require(positive(o.plateau_s), "plateau_s", "must be > 0");
  require(positive(o.ramp_s), "ramp_s", "must be > 0");
  require(positive(o.rest_s), "rest_s", "must be > 0");
  require(positive(o.turn_s), "turn_s", "must be > 0");
  require(!o.mountings.empty(), "mountings", "must not be empty");
  check_gravity(o.gravity_m_s2);
  std::vector<CalibrationSegment> segs;
  double t = 0.0;
  Eigen::Quaterniond current = face_orientation(o.mountings.front());
  auto dwell = [&](Face face, const std::string& label) {
    CalibrationSegment d;
    d.kind = CalibrationSegment::Kind::dwell;
    d.start_s = t;
    d.duration_s = o.rest_s;
    d.start_orientation = current;
    d.face = face;
    d.label = label;
    segs.push_back(d);
    t += o.rest_s;
  };
  for (const Face mounting : o.mountings) {
    const Eigen::Quaterniond q = face_orientation(mounting);
    if (!segs.empty()) {
      segs.push_back(turn_between(current, q, t, o.turn_s, std::string("remount ") + face_name(mounting)));
      t += o.turn_s;
    }
    current = q;
    dwell(mounting, std::string("rest ") + face_name(mounting));
    for (const double rate_deg_s : o.rates_deg_s) {
      for (const double direction : {1.0, -1.0}) {
        CalibrationSegment r;
        r.kind = CalibrationSegment::Kind::constant_rate;
        r.start_s = t;
        r.duration_s = 2.0 * o.ramp_s + o.plateau_s;
        r.start_orientation = current;
        r.axis_device = face_up_axis_device(mounting);  // the vertical turntable axis
        r.rate_rad_s = direction * rate_deg_s * kDegToRad;
        r.ramp_s = o.ramp_s;
        r.face = mounting;
        r.label = std::string(face_name(mounting)) + (direction > 0 ? " +" : " -") + std::to_string(rate_deg_s) +
                  " deg/s";
        segs.push_back(r);
        t += r.duration_s;
        const double angle = r.rate_rad_s * (o.ramp_s + o.plateau_s);
        current = (current * Eigen::Quaterniond(Eigen::AngleAxisd(angle, r.axis_device))).normalized();
        dwell(mounting, std::string("rest ") + face_name(mounting));
      }
    }
  }
  return CalibrationSchedule(std::move(segs), o.gravity_m_s2);
}

double CalibrationSchedule::duration_s() const { return segments_.back().end_s(); }

const CalibrationSegment& CalibrationSchedule::segment_at(double t_s) const {
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                                   [](double t, const CalibrationSegment& s) { return t < s.end_s(); });
  return it == segments_.end() ? segments_.back() : *it;
}

Kinematics CalibrationSchedule::at(double t_s) const {
  const CalibrationSegment& s = segment_at(t_s);
  const double tau = std::clamp(t_s - s.start_s, 0.0, s.duration_s);
  double angle = 0, rate = 0, accel = 0;  // about s.axis_device
  switch (s.kind) {
    case CalibrationSegment::Kind::dwell: break;
    case CalibrationSegment::Kind::turn: {
      const ShapeSample m = minimum_jerk_rise(tau / s.duration_s);
      angle = s.turn_angle_rad * m.value;
      rate = s.turn_angle_rad * m.d1 / s.duration_s;
      accel = s.turn_angle_rad * m.d2 / (s.duration_s * s.duration_s);
      break;
    }
    case CalibrationSegment::Kind::constant_rate: {
      // Rate = plateau·m(τ/ramp) in, plateau in the middle, plateau·(1 − m) out; angle its integral.
      const double w = s.rate_rad_s, tr = s.ramp_s, plateau_s = s.duration_s - 2.0 * tr;
      if (tau < tr) {
        const ShapeSample m = minimum_jerk_rise(tau / tr);
        angle = w * tr * minimum_jerk_rise_integral(tau / tr);
        rate = w * m.value;
        accel = w * m.d1 / tr;
      } else if (tau <= tr + plateau_s) {
        angle = w * (0.5 * tr + (tau - tr));
        rate = w;
      } else {
        const double v = (tau - tr - plateau_s) / tr;
        const ShapeSample m = minimum_jerk_rise(v);
        angle = w * (0.5 * tr + plateau_s + tr * (v - minimum_jerk_rise_integral(v)));
        rate = w * (1.0 - m.value);
        accel = -w * m.d1 / tr;
      }
      break;
    }
  }
  Kinematics k;
  k.position_m.setZero();
  k.velocity_m_s.setZero();
  k.acceleration_m_s2.setZero();
  k.orientation = (s.start_orientation * Eigen::Quaterniond(Eigen::AngleAxisd(angle, s.axis_device))).normalized();
  // About a device-fixed axis: ω and α in the device frame lie along it.
  k.angular_velocity_rad_s = rate * s.axis_device;
  k.angular_acceleration_rad_s2 = accel * s.axis_device;
  k.specific_force_m_s2 = specific_force(k.orientation, k.acceleration_m_s2, gravity_m_s2_);
  return k;
}

}  // namespace hil::rig
