// A measured trajectory played through the rig (docs/motion-rig.md: recorded motions): the CSV format,
// its transfer in the MotionLaw, and a cubic smoothing spline (knots at every sample) that gives the
// velocity, acceleration, angular velocity and angular acceleration the device needs.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "hil/rig/motion_law.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::rig {

struct Recording {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> position_m;     // device origin, world frame
  std::vector<Eigen::Quaterniond> orientation; // device -> world, unit norm
};

constexpr std::size_t kMinRecordingSamples = 4;
constexpr double kRecordingNormTolerance = 1e-2;  // |‖q‖ - 1| above this is refused, below normalised
constexpr double kDefaultSmoothingHz = 10.0;

// A bad recording file; what() is "<file>:<line>:<column>: <message>" (column = CSV field, from 1).
class RecordingError : public std::runtime_error {
 public:
  RecordingError(const std::filesystem::path& file, int line, int column, const std::string& message);
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  int line_, column_;
};

// Reads a recording CSV (header t_s,x_m,y_m,z_m,qw,qx,qy,qz; '#' comments); throws RecordingError.
Recording read_recording_csv(const std::filesystem::path& file);

// Puts the samples and the smoothing into the law (kind recorded).
void set_recording(const Recording& recording, double smoothing_hz, hil::v1::MotionLaw& law);

// The samples a law carries; throws std::invalid_argument naming the field when they are malformed.
Recording recording_of(const hil::v1::MotionLaw& law);

// A cubic smoothing spline with knots at every sample: minimises Σ (y_i - f(t_i))² + λ ∫ f''², with
// λ = 1 / (h̄ (2π smoothing_hz)⁴) so that a uniformly sampled sinusoid at smoothing_hz keeps half its
// amplitude. Natural ends (f'' = 0 at the first and last sample).
class SmoothingSpline {
 public:
  // Factorises the smoother for these times; throws std::invalid_argument when it cannot.
  SmoothingSpline(std::vector<double> t_s, double smoothing_hz);
  // Fits one channel (y has one value per time); the fit replaces the previous one for channel c.
  void fit(std::size_t channel, const std::vector<double>& y);
  // Value, first and second derivative of channel c at t (clamped to the recording's span).
  ShapeSample at(std::size_t channel, double t_s) const;
  double lambda() const { return lambda_; }
  const std::vector<double>& times() const { return t_; }

 private:
  struct Fit {
    std::vector<double> value, second;  // g_i and γ_i at the knots
  };
  std::vector<double> t_;
  double lambda_ = 0;
  std::vector<Fit> fits_;
  struct Solver;
  std::shared_ptr<Solver> solver_;
};

// The smoother's noise amplification at the recording's middle sample, averaged over the time between
// samples: RMS of the estimated derivative per unit standard deviation of white noise on the samples.
struct NoiseGains {
  double velocity_per_m = 0;       // m/s per m (also: rate, rad/s per rad of orientation noise)
  double acceleration_per_m = 0;   // m/s² per m (also: angular acceleration, rad/s² per rad)
};
NoiseGains noise_gains(const SmoothingSpline& spline);

// The recorded motion, smoothed: still at the first sample's pose before start_time_s, and at the last
// one's after the recording ends. Throws std::invalid_argument naming the field (a recording that does
// not start and end at rest is refused: the device would see a step in rate or velocity).
class RecordedMotion {
 public:
  RecordedMotion(const hil::v1::MotionLaw& law, double gravity_m_s2);
  Kinematics at(double t_s) const;
  const SmoothingSpline& spline() const { return spline_; }

 private:
  Kinematics smoothed(double tau_s) const;  // at recording time tau, inside the span
  void require_rest(double tau_s, const char* which) const;
  SmoothingSpline spline_;
  double start_s_, t0_, t1_;
  Eigen::Vector3d gravity_m_s2_;
};

}  // namespace hil::rig
