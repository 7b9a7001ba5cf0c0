// The reconstruction of records hours long: a static unit whose quantised signals span two wraps of the
// device's 32-bit microsecond clock (2 × 4294.967296 s), at a reduced rate so that the test stays cheap.
// Past about an hour the quadrature's share of the record's tolerance fell below what the integrand can
// resolve at such instants (docs/reconstruction.md: tolerance), and the recursion split every step down
// to the floating-point resolution of the time axis: the run never ended.
#include <cstdint>

#include <gtest/gtest.h>

#include "hil/reconstruction/reconstruction.hpp"

namespace hil::reconstruction {
namespace {

constexpr double kG = 9.80665;
constexpr double kWrapS = 4294.967296;  // 2^32 µs

// A level unit at rest, sampled at rate_hz from t0_s for duration_s: the true signals plus noise rounded
// to the converter's steps (the same structure as decoded scans: piecewise constant codes).
ImuRecord static_record(double t0_s, double duration_s, double rate_hz) {
  ImuRecord record;
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto code_noise = [&state] {  // −2..2 steps, a fixed linear congruential sequence
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(static_cast<int>((state >> 33) % 5) - 2);
  };
  const auto n = static_cast<std::int64_t>(duration_s * rate_hz);
  constexpr double kAccStep = 0.0124, kGyroStep = 0.0017;  // about one code of the paper's triads
  for (std::int64_t i = 0; i <= n; ++i) {
    record.t_s.push_back(t0_s + static_cast<double>(i) / rate_hz);
    record.angular_velocity_rad_s.emplace_back(kGyroStep * code_noise(), kGyroStep * code_noise(),
                                               kGyroStep * code_noise());
    record.specific_force_m_s2.emplace_back(kAccStep * code_noise(), kAccStep * code_noise(),
                                            kG + kAccStep * code_noise());
  }
  return record;
}

TEST(LongRecord, StaticRecordAcrossTwoClockWrapsEndsWithLinearWork) {
  const double duration_s = 2 * kWrapS + 10;
  const ImuRecord record = static_record(0, duration_s, 10);
  InitialState initial;
  ReconstructionOptions options;
  options.gravity_m_s2 = kG;
  const Trajectory trajectory = reconstruct(record, initial, options);
  ASSERT_EQ(trajectory.samples.size(), record.t_s.size());
  EXPECT_GT(trajectory.samples.back().t_s, 2 * kWrapS);
  // Linear work: a bounded number of integrand evaluations per CVODE step, wherever the step lies.
  const double per_step =
      static_cast<double>(trajectory.stats.quadrature_evaluations) / static_cast<double>(trajectory.stats.solver_steps);
  EXPECT_LT(per_step, 200.0) << trajectory.stats.quadrature_evaluations << " evaluations, "
                             << trajectory.stats.solver_steps << " steps";
  EXPECT_TRUE(trajectory.samples.back().position_m.allFinite());
  std::cout << trajectory.stats.solver_steps << " CVODE steps, " << per_step << " integrand evaluations per step\n";
  EXPECT_LT(trajectory.stats.max_orthogonality_error, 1e-6);
}

// The same short stretch of record reconstructed near t = 0 and just past the second wrap: the
// quadrature's work per step does not depend on where the record lies on the time axis.
TEST(LongRecord, WorkPerStepDoesNotGrowWithTheInstant) {
  ReconstructionOptions options;
  options.gravity_m_s2 = kG;
  // A record's tolerance share as a 2.4-hour record gives each step.
  options.quadrature.absolute_tolerance = 1e-9 * 20.0 / (2 * kWrapS + 20);
  auto evaluations_per_step = [&](double t0_s) {
    const ImuRecord record = static_record(t0_s, 20, 200);
    InitialState initial;
    initial.t_s = t0_s;
    const Trajectory trajectory = reconstruct(record, initial, options);
    return static_cast<double>(trajectory.stats.quadrature_evaluations) /
           static_cast<double>(trajectory.stats.solver_steps);
  };
  const double early = evaluations_per_step(0);
  const double late = evaluations_per_step(2 * kWrapS);
  EXPECT_LT(late, 4 * early + 50) << "early " << early << ", late " << late;
  std::cout << "early " << early << ", late " << late << "\n";
}

}  // namespace
}  // namespace hil::reconstruction
