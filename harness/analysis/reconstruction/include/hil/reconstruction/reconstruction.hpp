// Position and orientation from calibrated inertial signals (paper section II.A):
//   1. orientation R (device → world) from eq. 1, dR/dt = R·[ω]ₓ, integrated by SUNDIALS CVODE (Adams,
//      fixed-point iteration: the system is not stiff) at a tight tolerance, stopping at every sample
//      instant so that no step straddles a kink of the interpolated ω;
//   2. a = R·a′ + g_world (eq. 3, with g_world = (0, 0, −g): at rest a′ = (0, 0, g) in a level device);
//   3. velocity and position by adaptive Gauss-Lobatto quadrature (the paper's quadl) of a over each CVODE
//      step, with R between steps from CVODE's own dense output:
//        v(β) = v(α) + ∫ₐᵝ a(s) ds,   p(β) = p(α) + v(α)·(β − α) + ∫ₐᵝ (β − s)·a(s) ds.
// ω(t) and a′(t) between samples come from a StreamedRecordInterpolant (SampleInterpolant's arithmetic; cubic
// spline by default).
#pragma once

#include <functional>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "hil/reconstruction/lobatto.hpp"
#include "hil/reconstruction/nautical.hpp"
#include "hil/reconstruction/sample_interpolation.hpp"
#include "hil/reconstruction/streamed_interpolation.hpp"

namespace hil::reconstruction {

// Calibrated signals in the device frame at the device's sample instants.
struct ImuRecord {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> angular_velocity_rad_s;
  std::vector<Eigen::Vector3d> specific_force_m_s2;
};

struct InitialState {
  double t_s = 0;
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();  // device → world
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
};

struct ReconstructionOptions {
  Interpolation interpolation = Interpolation::cubic_spline;
  double relative_tolerance = 1e-10;  // CVODE, eq. 1
  double absolute_tolerance = 1e-12;  // CVODE, on each entry of R
  long max_steps_per_sample = 100'000;
  LobattoOptions quadrature;          // 1e-9 absolute, as the paper's quadl
  double gravity_m_s2 = 9.80665;
  // Polled once per record sample; returning true ends the reconstruction with ReconstructionInterrupted
  // (a long record's analysis stays interruptible). Empty: never stops.
  std::function<bool()> stop_requested;
};

// The reconstruction was asked to stop (ReconstructionOptions::stop_requested) before the record's end.
class ReconstructionInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PoseSample {
  double t_s = 0;
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  NauticalAngles angles;
};

struct ReconstructionStats {
  long solver_steps = 0;
  long solver_rhs_evaluations = 0;
  long quadrature_evaluations = 0;
  double max_orthogonality_error = 0;  // max over the samples of ‖RᵀR − I‖∞ (eq. 1 does not enforce it)
};

struct Trajectory {
  std::vector<PoseSample> samples;  // at initial.t_s, then at every record instant after it
  ReconstructionStats stats;
};

// Throws std::invalid_argument for an empty or inconsistent record, std::runtime_error if the solver fails,
// ReconstructionInterrupted when options.stop_requested says so.
Trajectory reconstruct(const ImuRecord& record, const InitialState& initial, const ReconstructionOptions& options = {});

// The same poses, each handed to `on_sample` as soon as it is computed instead of kept: a long record's
// trajectory is never held whole, and the record itself is moved into the interpolants (pass it with
// std::move to hold it once). Returns the solver's figures; throws as above.
ReconstructionStats reconstruct(ImuRecord record, const InitialState& initial, const ReconstructionOptions& options,
                                const std::function<void(const PoseSample&)>& on_sample);

// The same from a record appended to `record` and finished (its interpolation kind is the one used;
// options.interpolation is not read): where the record lives is the caller's, so a long record can stay
// on disk. The same poses, to the bit, as from an ImuRecord of the same samples.
ReconstructionStats reconstruct(const StreamedRecordInterpolant& record, const InitialState& initial,
                                const ReconstructionOptions& options,
                                const std::function<void(const PoseSample&)>& on_sample);

}  // namespace hil::reconstruction
