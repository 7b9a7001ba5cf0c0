// What a sensor senses: the true quantity of the rig through the sensor's own errors (paper II.E):
//   sensed = (1 + γ) · (a · v + k1 (u · v) + k2 (w · v))   (clamped to the range by the analog chain)
//   offset = offset0 + drift(T)                          (added to the sensor's output after the clamp)
// with a the sensitive axis tilted by the misalignment, u and w perpendicular to it (cross-axis k1, k2),
// v the true vector in the device frame: the angular velocity for a gyroscope, and for an accelerometer
// the specific force at its own position r on the board, f + α × r + ω × (ω × r) (the tangential and
// centripetal terms of its lever arm). drift(T) = (drift + e0)(T − 25 °C), or the paper's eq. 6.
// T is the unit's temperature; the thermal sensor senses T itself, with its own offset.
// The analog chain then adds the random noise and the electronics.
// Each trial draws γ, offset, misalignment and e0 once, uniformly within the profile's ranges, from its
// own generator stream, so that a trial replays exactly from its seed.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

#include "hil/v1/frames.pb.h"

namespace hil::device {

// Rng stream of a sensor's error draws: kSensorErrorStreamBase + mux_input (outside the noise streams).
inline constexpr std::uint64_t kSensorErrorStreamBase = 0x5345'4E53'0000'0000ULL;  // "SENS"
inline constexpr double kThermalReferenceC = 25.0;

class SensorModel {
 public:
  // Draws this trial's errors; throws std::invalid_argument naming the field for a negative range.
  SensorModel(const hil::v1::AnalogChannel& channel, std::uint64_t seed);

  // The quantity the sensor responds to, in its input unit. `vector_device` is the specific force (m/s²)
  // or the angular velocity (rad/s) in the device frame; unused by the thermal sensor.
  double sensed(const Eigen::Vector3d& vector_device, double temperature_c) const {
    return kind_ == hil::v1::CHANNEL_KIND_THERMAL ? gain_ * temperature_c : gain_ * response_.dot(vector_device);
  }
  // The specific force at this accelerometer's position, from the one at the device origin.
  Eigen::Vector3d at_position(const Eigen::Vector3d& specific_force_m_s2, const Eigen::Vector3d& omega_rad_s,
                              const Eigen::Vector3d& alpha_rad_s2) const {
    return specific_force_m_s2 + alpha_rad_s2.cross(position_m_) + omega_rad_s.cross(omega_rad_s.cross(position_m_));
  }
  bool has_lever_arm() const { return !position_m_.isZero(); }
  // The offset of the sensor's output at temperature T, in its input unit.
  double offset(double temperature_c) const;
  // Both, as one number (for checks): sensed + offset.
  double input(const Eigen::Vector3d& vector_device, double temperature_c) const {
    return sensed(vector_device, temperature_c) + offset(temperature_c);
  }

  const hil::v1::SensorErrors& errors() const { return errors_; }

 private:
  hil::v1::ChannelKind kind_;
  Eigen::Vector3d axis_;
  Eigen::Vector3d response_;    // axis_ plus the cross-axis terms: sensed = gain · response · v
  Eigen::Vector3d position_m_;  // accelerometers: where on the board (nominal + p_e)
  double gain_;
  double drift_unit_per_c_;  // linear law: nominal drift + this trial's e0; eq. 6: e0 only
  bool eq6_ = false;
  hil::v1::SensorErrors errors_;
};

}  // namespace hil::device
