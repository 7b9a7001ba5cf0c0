// The Sallen-Key low-pass: discretisation, frequency response, step response, exactness, speed.
#include "hil/device/butterworth.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace hil::device {
namespace {

// Test properties keep their digits (std::to_string would print small errors as 0.000000).
std::string sci(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6e", value);
  return text;
}

constexpr double kPi = std::numbers::pi;
constexpr double kButterworthQ = 1.0 / std::numbers::sqrt2;
constexpr double kCutoffHz = 14.0;
constexpr std::int64_t kStep10kHzNs = 100'000;

// The same discretisation from the 2x2 closed form, as an independent reference:
//   e^{At} = e^{-σt} [cosh(βt) I + sinh(βt)/β (A + σI)], σ = w0/(2Q), β = sqrt(σ² - w0²) (complex if Q > 1/2),
//   gamma0 = A⁻¹ (phi - I) B,  gamma1 = A⁻¹ (gamma0 - h B)  (integration by parts).
FohDiscretisation closed_form(const Eigen::Matrix2d& a, const Eigen::Vector2d& b, double w0, double q, double h) {
  const double sigma = w0 / (2.0 * q);
  const std::complex<double> beta = std::sqrt(std::complex<double>(sigma * sigma - w0 * w0));
  const double c = std::real(std::cosh(beta * h));
  const double s_over_beta = std::real(std::sinh(beta * h) / beta);
  FohDiscretisation d;
  d.phi = std::exp(-sigma * h) * (c * Eigen::Matrix2d::Identity() + s_over_beta * (a + sigma * Eigen::Matrix2d::Identity()));
  const Eigen::Matrix2d a_inv = a.inverse();
  d.gamma0 = a_inv * (d.phi - Eigen::Matrix2d::Identity()) * b;
  d.gamma1 = a_inv * (d.gamma0 - h * b);
  return d;
}

TEST(SallenKeyLowPass, MatrixExponentialMatchesClosedForm) {
  for (double q : {kButterworthQ, 0.4, 2.0}) {
    for (std::int64_t step_ns : {std::int64_t{50'000}, kStep10kHzNs, std::int64_t{10'000'000}}) {
      const SallenKeyLowPass filter(kCutoffHz, q, step_ns);
      const double w0 = 2.0 * kPi * kCutoffHz;
      const FohDiscretisation ref =
          closed_form(filter.state_matrix(), filter.input_matrix(), w0, q, filter.step_s());
      const FohDiscretisation& got = filter.discretisation();
      SCOPED_TRACE("q " + std::to_string(q) + ", step_ns " + std::to_string(step_ns));
      // The closed form loses digits to cancellation in phi - I for small steps: compare at 1e-9 relative.
      EXPECT_LT((got.phi - ref.phi).norm(), 1e-12 * ref.phi.norm());
      EXPECT_LT((got.gamma0 - ref.gamma0).norm(), 1e-9 * ref.gamma0.norm());
      EXPECT_LT((got.gamma1 - ref.gamma1).norm(), 1e-9 * ref.gamma1.norm());
    }
  }
}

TEST(SallenKeyLowPass, RejectsBadParametersByName) {
  const auto message_of = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no exception)";
  };
  EXPECT_NE(message_of([] { SallenKeyLowPass(0.0, kButterworthQ, kStep10kHzNs); }).find("cutoff_hz"), std::string::npos);
  EXPECT_NE(message_of([] { SallenKeyLowPass(NAN, kButterworthQ, kStep10kHzNs); }).find("cutoff_hz"), std::string::npos);
  EXPECT_NE(message_of([] { SallenKeyLowPass(kCutoffHz, -1.0, kStep10kHzNs); }).find("q must"), std::string::npos);
  EXPECT_NE(message_of([] { SallenKeyLowPass(kCutoffHz, INFINITY, kStep10kHzNs); }).find("q must"), std::string::npos);
  EXPECT_NE(message_of([] { SallenKeyLowPass(kCutoffHz, kButterworthQ, 0); }).find("step_ns"), std::string::npos);
}

TEST(SallenKeyLowPass, AnalyticResponseIsButterworthAtCutoff) {
  const SallenKeyLowPass filter(kCutoffHz, kButterworthQ, kStep10kHzNs);
  EXPECT_NEAR(std::abs(filter.analytic_response(0.0)), 1.0, 1e-15);
  EXPECT_NEAR(std::abs(filter.analytic_response(kCutoffHz)), 1.0 / std::numbers::sqrt2, 1e-15);
  EXPECT_NEAR(std::arg(filter.analytic_response(kCutoffHz)), -kPi / 2.0, 1e-15);
  // Maximally flat: |H|² = 1 / (1 + (f/fc)^4).
  for (double f : {1.0, 5.0, 50.0, 500.0}) {
    EXPECT_NEAR(std::norm(filter.analytic_response(f)), 1.0 / (1.0 + std::pow(f / kCutoffHz, 4)), 1e-15);
  }
}

TEST(SallenKeyLowPass, DcGainIsOneAndSteadyStartHasNoTransient) {
  SallenKeyLowPass filter(kCutoffHz, kButterworthQ, kStep10kHzNs);
  filter.reset_steady(2.5);
  for (int i = 0; i < 20'000; ++i) ASSERT_EQ(filter.step(2.5), 2.5);  // a fixed point, bit for bit

  filter.reset_steady(0.0);
  for (int i = 0; i < 20'000; ++i) filter.step(1.0);  // 2 s: 124 time constants
  EXPECT_NEAR(filter.output(), 1.0, 1e-15);
}

// The step() form relies on gamma0 = -(phi - I) e1, which holds because A e1 = -B.
TEST(SallenKeyLowPass, DiscretisationIsConsistentAtDc) {
  for (std::int64_t step_ns : {std::int64_t{50'000}, kStep10kHzNs, std::int64_t{1'000'000}}) {
    const SallenKeyLowPass filter(kCutoffHz, kButterworthQ, step_ns);
    const FohDiscretisation& d = filter.discretisation();
    const Eigen::Vector2d from_phi = -(d.phi - Eigen::Matrix2d::Identity()).col(0);
    EXPECT_LT((d.gamma0 - from_phi).norm(), 1e-15) << step_ns;
  }
}

struct SineFit {
  double gain;
  double phase_rad;
};

// Drives the filter with amplitude * sin(2π f t) on its grid, lets the transient decay (1 s, e^-62), and
// fits a sin + b cos + c by least squares over a whole number of periods.
SineFit measure_sine_response(SallenKeyLowPass& filter, double f_hz, double periods) {
  const double h = filter.step_s();
  const double amplitude = 1.0;
  const double w = 2.0 * kPi * f_hz;
  const long settle_steps = std::lround(1.0 / h);
  const long fit_steps = std::lround(periods / f_hz / h);
  filter.reset_steady(0.0);
  long k = 0;
  for (; k < settle_steps; ++k) filter.step(amplitude * std::sin(w * (k + 1) * h));
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (long i = 0; i < fit_steps; ++i, ++k) {
    const double t = (k + 1) * h;
    const double y = filter.step(amplitude * std::sin(w * t));
    const Eigen::Vector3d basis(std::sin(w * t), std::cos(w * t), 1.0);
    normal += basis * basis.transpose();
    rhs += basis * y;
  }
  const Eigen::Vector3d coef = normal.ldlt().solve(rhs);
  return {std::hypot(coef(0), coef(1)) / amplitude, std::atan2(coef(1), coef(0))};
}

// What the exact FOH discretisation must give for a sampled sine: the linearly interpolated input
// carries the sine times sinc²(f h) plus images at f + m fs, which the output samples fold back onto f.
std::complex<double> foh_sampled_response(const SallenKeyLowPass& filter, double f_hz) {
  const double h = filter.step_s();
  const double fs = 1.0 / h;
  const auto sinc = [](double x) { return x == 0.0 ? 1.0 : std::sin(kPi * x) / (kPi * x); };
  std::complex<double> sum = 0.0;
  for (int m = -200; m <= 200; ++m) {
    const double f = f_hz + m * fs;
    const double s = sinc(f * h);
    sum += filter.analytic_response(f) * (s * s);
  }
  return sum;
}

TEST(SallenKeyLowPass, SineResponseMatchesAnalyticAt1And14And50Hz) {
  for (std::int64_t step_ns : {kStep10kHzNs, std::int64_t{50'000}}) {
    for (double f_hz : {1.0, 14.0, 50.0}) {
      SallenKeyLowPass filter(kCutoffHz, kButterworthQ, step_ns);
      const SineFit fit = measure_sine_response(filter, f_hz, f_hz < 5.0 ? 2.0 : 14.0 * std::ceil(f_hz / 14.0));
      const std::complex<double> analytic = filter.analytic_response(f_hz);
      const double gain_error = fit.gain / std::abs(analytic) - 1.0;
      const double phase_error_deg = (fit.phase_rad - std::arg(analytic)) * 180.0 / kPi;
      const std::complex<double> predicted = foh_sampled_response(filter, f_hz);
      const double gain_error_vs_foh = fit.gain / std::abs(predicted) - 1.0;
      const double phase_error_vs_foh_deg = (fit.phase_rad - std::arg(predicted)) * 180.0 / kPi;
      std::printf("step %lld ns, %5.1f Hz: gain %.9f, relative gain error %+.3e, phase error %+.3e deg; "
                  "against sinc²-corrected FOH prediction %+.3e, %+.3e deg\n",
                  static_cast<long long>(step_ns), f_hz, fit.gain, gain_error, phase_error_deg, gain_error_vs_foh,
                  phase_error_vs_foh_deg);
      const std::string key = "step_" + std::to_string(step_ns) + "ns_" + std::to_string(static_cast<int>(f_hz)) + "Hz";
      RecordProperty(key + "_gain_error", sci(gain_error));
      RecordProperty(key + "_phase_error_deg", sci(phase_error_deg));
      EXPECT_LT(std::abs(gain_error), 1e-4) << f_hz << " Hz";
      EXPECT_LT(std::abs(phase_error_deg), 0.01) << f_hz << " Hz";
      // The residual is entirely the interpolation's sinc²: against that prediction it is at rounding level.
      EXPECT_LT(std::abs(gain_error_vs_foh), 1e-9) << f_hz << " Hz";
      EXPECT_LT(std::abs(phase_error_vs_foh_deg), 1e-7) << f_hz << " Hz";
    }
  }
}

TEST(SallenKeyLowPass, MinusThreeDecibelsAndMinusNinetyDegreesAtCutoff) {
  SallenKeyLowPass filter(kCutoffHz, kButterworthQ, kStep10kHzNs);
  const SineFit fit = measure_sine_response(filter, kCutoffHz, 14.0);
  EXPECT_NEAR(20.0 * std::log10(fit.gain), -3.0103, 1e-3);
  EXPECT_NEAR(fit.phase_rad * 180.0 / kPi, -90.0, 0.01);
}

TEST(SallenKeyLowPass, StepResponseOvershootIsButterworths) {
  SallenKeyLowPass filter(kCutoffHz, kButterworthQ, kStep10kHzNs);
  filter.reset_steady(0.0);
  double peak = 0.0;
  long peak_step = 0;
  for (long k = 1; k <= 5'000; ++k) {
    const double y = filter.step(1.0);
    if (y > peak) {
      peak = y;
      peak_step = k;
    }
  }
  // ζ = 1/(2Q): overshoot e^{-πζ/√(1-ζ²)} = e^{-π} = 4.32 % at t = π/ωd (+ h/2 for the one-step ramp).
  const double zeta = 1.0 / (2.0 * kButterworthQ);
  const double overshoot = std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
  const double wd = 2.0 * kPi * kCutoffHz * std::sqrt(1.0 - zeta * zeta);
  EXPECT_NEAR(overshoot, 0.0432139, 1e-7);
  EXPECT_NEAR(peak - 1.0, overshoot, 1e-6);
  EXPECT_NEAR(peak_step * filter.step_s(), kPi / wd + filter.step_s() / 2.0, 1.0 * filter.step_s());
  RecordProperty("overshoot", sci(peak - 1.0));
}

// Powered up at rest with the input already stepped (the 1 − cos law's acceleration at t = 0): the output
// is the exact step response from rest, y(t) = 1 − e^{−ζω0 t}(cos ωd t + ζ/√(1−ζ²) sin ωd t), with no
// half-step ramp (reset_steady(0) then step(1) ramps the input over the first step instead).
TEST(SallenKeyLowPass, PoweredUpAtRestThenSteppedIsTheExactStepResponse) {
  SallenKeyLowPass filter(kCutoffHz, kButterworthQ, kStep10kHzNs);
  filter.reset_at_rest(0.0, 1.0);
  EXPECT_EQ(filter.output(), 0.0);
  const double zeta = 1.0 / (2.0 * kButterworthQ), w0 = 2.0 * kPi * kCutoffHz;
  const double wd = w0 * std::sqrt(1.0 - zeta * zeta);
  double worst = 0.0;
  for (long k = 1; k <= 2'000; ++k) {
    const double t = static_cast<double>(k) * filter.step_s();
    const double exact = 1.0 - std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
    worst = std::max(worst, std::abs(filter.step(1.0) - exact));
  }
  EXPECT_LT(worst, 1e-12);
}

// For a piecewise-linear input the discrete output is the continuous response at the grid points:
// check against RK4 on the physical ODE y'' = w0² (u - y) - (w0/Q) y' with 64 substeps per step.
TEST(SallenKeyLowPass, ExactForPiecewiseLinearInput) {
  SallenKeyLowPass filter(kCutoffHz, kButterworthQ, kStep10kHzNs);
  const double h = filter.step_s();
  const double w0 = 2.0 * kPi * kCutoffHz;
  std::vector<double> u(3'001);
  unsigned state = 12345;
  for (double& v : u) {
    state = state * 1103515245U + 12345U;
    v = static_cast<double>(state >> 8) / static_cast<double>(1U << 24) * 2.0 - 1.0;
  }
  filter.reset_steady(u[0]);
  double y = u[0];
  double dy = 0.0;
  double worst = 0.0;
  constexpr int kSub = 64;
  const double dt = h / kSub;
  for (std::size_t k = 0; k + 1 < u.size(); ++k) {
    const auto input = [&](double tau) { return u[k] + (u[k + 1] - u[k]) * tau / h; };
    const auto accel = [&](double yy, double vv, double tau) { return w0 * w0 * (input(tau) - yy) - (w0 / kButterworthQ) * vv; };
    for (int j = 0; j < kSub; ++j) {
      const double t = j * dt;
      const double k1y = dy, k1v = accel(y, dy, t);
      const double k2y = dy + 0.5 * dt * k1v, k2v = accel(y + 0.5 * dt * k1y, k2y, t + 0.5 * dt);
      const double k3y = dy + 0.5 * dt * k2v, k3v = accel(y + 0.5 * dt * k2y, k3y, t + 0.5 * dt);
      const double k4y = dy + dt * k3v, k4v = accel(y + dt * k3y, k4y, t + dt);
      y += dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
      dy += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    worst = std::max(worst, std::abs(filter.step(u[k + 1]) - y));
  }
  EXPECT_LT(worst, 1e-12);
  RecordProperty("worst_vs_rk4", sci(worst));
}

TEST(SallenKeyLowPass, NoiseBandwidthIsTheIntegralOfGainSquared) {
  const SallenKeyLowPass filter(kCutoffHz, kButterworthQ, kStep10kHzNs);
  EXPECT_NEAR(filter.noise_bandwidth_hz(), kCutoffHz * (kPi / 4.0) / std::sin(kPi / 4.0), 1e-12);
  // Simpson's rule on [0, 200 fc] plus the (fc/f)^4 tail beyond.
  const double f_max = 200.0 * kCutoffHz;
  const int n = 200'000;
  const double df = f_max / n;
  double integral = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    integral += w * std::norm(filter.analytic_response(i * df));
  }
  integral = integral * df / 3.0 + std::pow(kCutoffHz, 4) / (3.0 * std::pow(f_max, 3));
  EXPECT_NEAR(integral / filter.noise_bandwidth_hz(), 1.0, 1e-9);

  for (double q : {0.5, 1.0, 3.0}) {
    const SallenKeyLowPass other(kCutoffHz, q, kStep10kHzNs);
    EXPECT_DOUBLE_EQ(other.noise_bandwidth_hz(), kPi * q * kCutoffHz / 2.0);
  }
}

// A unit sample of white noise is a triangle pulse of area h for the filter: the discrete impulse
// response's energy times the step rate is 2 ENBW (the basis of the chain's noise scaling).
TEST(SallenKeyLowPass, DiscreteNoiseGainIsTwiceTheNoiseBandwidthOverStepRate) {
  for (std::int64_t step_ns : {kStep10kHzNs, std::int64_t{50'000}}) {
    SallenKeyLowPass filter(kCutoffHz, kButterworthQ, step_ns);
    filter.reset_steady(0.0);
    double energy = filter.step(1.0) * filter.output();
    const long steps = std::lround(3.0 / filter.step_s());
    for (long k = 0; k < steps; ++k) {
      const double y = filter.step(0.0);
      energy += y * y;
    }
    const double ratio = energy / filter.step_s() / (2.0 * filter.noise_bandwidth_hz());
    EXPECT_NEAR(ratio, 1.0, 1e-4) << step_ns;
    RecordProperty("noise_gain_ratio_" + std::to_string(step_ns), sci(ratio));
  }
}

// Not a pass/fail figure (machines differ): records the cost of one step.
TEST(SallenKeyLowPass, StepCostIsRecorded) {
  std::vector<SallenKeyLowPass> filters(7, SallenKeyLowPass(kCutoffHz, kButterworthQ, kStep10kHzNs));
  for (auto& f : filters) f.reset_steady(0.0);
  constexpr long kSteps = 2'000'000;
  double sink = 0.0;
  // Processor time, not wall time: the figure should not depend on what else the machine runs.
  const std::clock_t start = std::clock();
  for (long k = 0; k < kSteps; ++k) {
    const double u = (k & 1023) * 1e-3;
    for (auto& f : filters) sink += f.step(u);
  }
  const double seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
  const double ns_per_step = seconds * 1e9 / (kSteps * 7.0);
  std::printf("filter step: %.2f ns (sink %g)\n", ns_per_step, sink);
  RecordProperty("ns_per_filter_step", sci(ns_per_step));
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(SallenKeyLowPass, ContinueFromKeepsOutputAndSlopeAcrossAChangeOfParts) {
  constexpr std::int64_t kStepNs = 100'000;
  SallenKeyLowPass nominal(14.0, 1.0 / std::sqrt(2.0), kStepNs);
  nominal.reset_steady(0.0);
  for (int k = 0; k < 200; ++k) nominal.step(1.0);  // 20 ms into a 1-V step: rising fast
  SallenKeyLowPass drifted(7.0, 1.0 / std::sqrt(2.0), kStepNs);  // both capacitors × 2
  drifted.continue_from(nominal);
  EXPECT_EQ(drifted.output(), nominal.output());
  // One more step of each: the first-order change y' h is the same (v = y'/w0 rescaled), only the
  // second-order term differs with w0.
  const double y = nominal.output();
  const double rise_nominal = nominal.step(1.0) - y, rise_drifted = drifted.step(1.0) - y;
  ASSERT_GT(rise_nominal, 1e-3);
  EXPECT_NEAR(rise_drifted / rise_nominal, 1.0, 0.01);
  // And from there on it settles at the new cell's pace, to the same DC value.
  for (int k = 0; k < 20'000; ++k) drifted.step(1.0);
  EXPECT_NEAR(drifted.output(), 1.0, 1e-12);
}

}  // namespace
}  // namespace hil::device
