// Least-squares calibration of a sensor triad (paper section II.D, eq. 4 and 5): C = L·Sᵀ·(S·Sᵀ)⁻¹,
// with L the imposed quantities (3 × n) and S what the unit measured (3 × n). With an offset term S is
// augmented by a row of ones, so C is 3 × 4 and calibrated = C·[measured; 1].
#pragma once

#include <string>

#include <Eigen/Dense>

namespace hil::reconstruction {

struct TriadCalibration {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  // C: measured units to physical units
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();      // added after the matrix (physical units)

  Eigen::Vector3d apply(const Eigen::Vector3d& measured) const { return matrix * measured + offset; }
};

struct CalibrationFit {
  TriadCalibration calibration;
  Eigen::Vector3d residual_rms = Eigen::Vector3d::Zero();  // per axis, physical units, over the n columns
  Eigen::Vector3d residual_max = Eigen::Vector3d::Zero();
  double condition_number = 0;  // of S·Sᵀ; large means the motions did not excite every axis
};

// imposed: 3 × n, measured: 3 × n (same column order). with_offset adds the row of ones. Throws
// std::invalid_argument (naming `what`) if the shapes differ, there are too few columns, or S·Sᵀ is
// singular to working precision (the motions do not span the axes).
CalibrationFit fit_triad_calibration(const Eigen::Matrix3Xd& imposed, const Eigen::Matrix3Xd& measured,
                                     bool with_offset, const std::string& what);

}  // namespace hil::reconstruction
