// What a sensor senses: the true quantity of the rig through the sensor's own errors (paper II.E):
//   sensed = (1 + γ) · (a · v)                      (clamped to the sensor's range by the analog chain)
//   offset = offset0 + (drift + e0) · (T − 25 °C)   (added to the sensor's output after the clamp)
// with a the sensitive axis tilted by the misalignment, v the true vector (specific force or rate) in the
// device frame, T the unit's temperature. The thermal sensor senses T itself, with its own offset.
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
    return kind_ == hil::v1::CHANNEL_KIND_THERMAL ? gain_ * temperature_c : gain_ * axis_.dot(vector_device);
  }
  // The offset of the sensor's output at temperature T, in its input unit.
  double offset(double temperature_c) const {
    return errors_.offset_unit() + drift_unit_per_c_ * (temperature_c - kThermalReferenceC);
  }
  // Both, as one number (for checks): sensed + offset.
  double input(const Eigen::Vector3d& vector_device, double temperature_c) const {
    return sensed(vector_device, temperature_c) + offset(temperature_c);
  }

  const hil::v1::SensorErrors& errors() const { return errors_; }

 private:
  hil::v1::ChannelKind kind_;
  Eigen::Vector3d axis_;
  double gain_;
  double drift_unit_per_c_;  // nominal drift + this trial's e0
  hil::v1::SensorErrors errors_;
};

}  // namespace hil::device
