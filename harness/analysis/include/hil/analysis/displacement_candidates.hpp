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

// The true pose at a motion instant: device → world orientation and the origin's position.
struct TruePoseAt {
  Eigen::Matrix3d orientation;
  Eigen::Vector3d position_m;
};

// Each candidate's error over the interval as {final_m, max_m, mean_m, rms_m}, keyed by its name.
// `record`, `initial` and `options` are the ones `trajectory` was reconstructed from; the true_tilt
// candidate reconstructs once more (the cost of one reconstruction).
nlohmann::json displacement_candidates(const hil::reconstruction::ImuRecord& record,
                                       const hil::reconstruction::InitialState& initial,
                                       const hil::reconstruction::ReconstructionOptions& options,
                                       const hil::reconstruction::Trajectory& trajectory,
                                       const std::function<TruePoseAt(double t_s)>& truth_at);

// |e(t) − fit(t)| for the per-axis least-squares polynomial of `degree` (1 or 2) over the samples.
std::vector<double> detrended_error_m(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& error_m,
                                      int degree);

}  // namespace hil::harness
