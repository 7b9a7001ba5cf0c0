// What the receiver hands to the analysis: the decoded scans of both triads and the thermal channel.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Dense>

namespace hil::harness {

// The decoded scans in the nominal conversion's physical units (device frame).
struct DecodedImu {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> gyro_rad_s;
  std::vector<Eigen::Vector3d> acc_m_s2;
  std::vector<double> temperature_c;  // the LM335 channel
};

// One decoded scan in those units (temperature_c 0 when the profile has no thermal channel).
using DecodedScanVisitor = std::function<void(double t_s, const Eigen::Vector3d& gyro_rad_s,
                                              const Eigen::Vector3d& acc_m_s2, double temperature_c)>;

}  // namespace hil::harness
