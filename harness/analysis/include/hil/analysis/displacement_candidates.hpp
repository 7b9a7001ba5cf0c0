// Candidate definitions of the paper's displacement error (docs/reproduction.md, "Displacement"). Our
// figure is |p_est − p_true| of the reconstruction as the paper's section II.A describes it; under gravity a
// tilt error δ leaks ½·g·δ·t² into it, so the paper's millimetres after 4 s with about 1° of orientation
// error cannot be that figure. Each candidate is what the paper's figure could have been instead:
//   true_tilt            the same reconstruction with gravity removed through the TRUE orientation: what
//                        is left is the accelerometers' own error (the tilt's leak taken out);
//   detrended_linear     |e − (c0 + c1·t)|, e = p_est − p_true with its least-squares line removed per axis
//                        (a velocity drift taken out, as a drift correction at the ends would);
//   detrended_quadratic  the same with a parabola (a constant acceleration error, the tilt's leak to first
//                        order, taken out).
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "hil/reconstruction/reconstruction.hpp"

namespace hil::harness {

// Fed with every compared instant of a reconstruction, in time order; finish() gives each candidate's
// error over the interval as {final_m, max_m, mean_m, rms_m}, keyed by its name. The true_tilt candidate
// reconstructs once more from a copy of the record (the cost of one reconstruction).
class DisplacementCandidates {
 public:
  // The record, initial state and options the compared reconstruction runs from.
  DisplacementCandidates(hil::reconstruction::ImuRecord record, const hil::reconstruction::InitialState& initial,
                         const hil::reconstruction::ReconstructionOptions& options);
  // One compared instant: the estimated orientation and position, the true ones (device → world, world).
  void add(double t_s, const Eigen::Matrix3d& estimated_orientation, const Eigen::Vector3d& estimated_position_m,
           const Eigen::Matrix3d& true_orientation, const Eigen::Vector3d& true_position_m);
  nlohmann::json finish() const;

 private:
  hil::reconstruction::ImuRecord record_;
  hil::reconstruction::InitialState initial_;
  hil::reconstruction::ReconstructionOptions options_;
  std::vector<double> t_s_;
  std::vector<Eigen::Vector3d> error_m_, true_position_m_;
  std::vector<Eigen::Matrix3d> estimated_orientation_, true_orientation_;
};

// |e(t) − fit(t)| for the per-axis least-squares polynomial of `degree` (1 or 2) over the samples.
std::vector<double> detrended_error_m(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& error_m,
                                      int degree);

}  // namespace hil::harness
