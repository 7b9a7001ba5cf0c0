// Device steps built in a test, for a node stepped by direct calls (no transport, inputs inline).
#pragma once

#include <cstdint>
#include <functional>

#include <Eigen/Core>

#include "hil/v1/frames.pb.h"

namespace hil::test {

// What the rig gives the device at one instant of the analog grid.
struct RigSample {
  Eigen::Vector3d specific_force_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();
  double temperature_c = 25.0;
  Eigen::Vector3d angular_acceleration_rad_s2 = Eigen::Vector3d::Zero();  // the lever arms' input
};

// A DeviceStep over [t_begin_ns, t_begin_ns + quantum_ns] with the rig's samples from next_sample_ns up
// to the quantum's end (included, as the rig sends them), each from `sample_at`; next_sample_ns is
// advanced past them.
inline hil::v1::Frame device_step(int64_t t_begin_ns, int64_t quantum_ns, int64_t sample_period_ns, int64_t& next_sample_ns,
                                  const std::function<RigSample(int64_t t_ns)>& sample_at) {
  hil::v1::Frame frame;
  auto* step = frame.mutable_device_step();
  step->set_t_begin_ns(t_begin_ns);
  step->set_t_end_ns(t_begin_ns + quantum_ns);
  auto* rig = step->mutable_rig();
  rig->set_t_first_ns(next_sample_ns);
  rig->set_sample_period_ns(sample_period_ns);
  uint32_t count = 0;
  for (; next_sample_ns <= t_begin_ns + quantum_ns; next_sample_ns += sample_period_ns, ++count) {
    const RigSample s = sample_at(next_sample_ns);
    for (int k = 0; k < 3; ++k) rig->add_specific_force_m_s2(s.specific_force_m_s2[k]);
    for (int k = 0; k < 3; ++k) rig->add_angular_velocity_rad_s(s.angular_velocity_rad_s[k]);
    for (int k = 0; k < 3; ++k) rig->add_angular_acceleration_rad_s2(s.angular_acceleration_rad_s2[k]);
    rig->add_temperature_c(s.temperature_c);
  }
  rig->set_sample_count(count);
  return frame;
}

}  // namespace hil::test
