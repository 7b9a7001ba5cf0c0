// The watchdog kick policy: kick only on progress (scans taken and the ring drained while sampling,
// loop passes while stopped), so that a loop that runs but does not work stops kicking.
#include <cstdint>

#include <gtest/gtest.h>

#include "fake_hal.hpp"
#include "fw_error.h"
#include "fw_watchdog.h"

namespace {

fw_watchdog_progress_t progress(bool sampling, std::uint32_t accepted, std::uint32_t pending, std::uint32_t loops) {
  fw_watchdog_progress_t p{};
  p.sampling = sampling;
  p.scans_accepted = accepted;
  p.scans_pending = pending;
  p.loop_iterations = loops;
  return p;
}

bool kick(const fw_watchdog_progress_t& last, const fw_watchdog_progress_t& now) {
  return fw_watchdog_should_kick(&last, &now);
}

bool step(fw_watchdog_policy_t& policy, const fw_watchdog_progress_t& now) {
  return fw_watchdog_policy_step(&policy, &now);
}

class FwWatchdog : public ::testing::Test {
 protected:
  void SetUp() override { fake_hal::reset(); }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }
};

TEST_F(FwWatchdog, SamplingKicksOnlyWhenScansWereTakenAndTheRingIsDrained) {
  const auto last = progress(true, 100, 0, 50);
  EXPECT_TRUE(kick(last, progress(true, 101, 0, 51)));
  EXPECT_TRUE(kick(last, progress(true, 104, 0, 51)));
  EXPECT_FALSE(kick(last, progress(true, 100, 0, 51))) << "no scan taken";
  EXPECT_FALSE(kick(last, progress(true, 100, 0, 5000))) << "spinning is not progress";
  EXPECT_FALSE(kick(last, progress(true, 101, 3, 51))) << "ring not drained";
  EXPECT_TRUE(kick(progress(true, 0xFFFFFFFFu, 0, 0), progress(true, 0, 0, 1)))
      << "the counter wraps";
}

TEST_F(FwWatchdog, StoppedKicksOnLoopPasses) {
  const auto last = progress(false, 100, 0, 50);
  EXPECT_TRUE(kick(last, progress(false, 100, 0, 51)));
  EXPECT_FALSE(kick(last, progress(false, 100, 0, 50)));
  // Sampling started since the last kick: it needs a scan now.
  EXPECT_FALSE(kick(last, progress(true, 100, 0, 60)));
}

TEST_F(FwWatchdog, AHungLoopStopsKickingAndTheDeviceResetsInTime) {
  // Simulated main loop at 200 Hz: one scan per 5 ms, drained each pass, until it hangs at 1 s
  // (still running, the ISR filling the ring, nothing drained). The watchdog times out 100 ms after
  // the last kick.
  fw_watchdog_policy_t policy;
  fw_watchdog_progress_t now = progress(true, 0, 0, 0);
  fw_watchdog_policy_reset(&policy, &now);
  std::uint64_t last_kick_us = 0;
  std::uint64_t reset_at_us = 0;
  for (std::uint64_t t_us = 5000; t_us <= 2'000'000 && reset_at_us == 0; t_us += 5000) {
    const bool hung = t_us > 1'000'000;
    ++now.loop_iterations;
    if (hung) {
      ++now.scans_pending;
    } else {
      ++now.scans_accepted;
      now.scans_pending = 0;
    }
    if (fw_watchdog_policy_step(&policy, &now)) {
      last_kick_us = t_us;
    }
    if (t_us - last_kick_us >= FW_WATCHDOG_TIMEOUT_US) {
      reset_at_us = t_us;
    }
  }
  EXPECT_EQ(last_kick_us, 1'000'000u);
  EXPECT_EQ(reset_at_us, 1'100'000u);
  EXPECT_EQ(policy.kicks, 200u);
}

TEST_F(FwWatchdog, PolicyRecordsOnlyRealKicks) {
  fw_watchdog_policy_t policy;
  const auto boot = progress(true, 0, 0, 0);
  fw_watchdog_policy_reset(&policy, &boot);
  EXPECT_FALSE(step(policy, progress(true, 0, 1, 1)));
  EXPECT_FALSE(step(policy, progress(true, 1, 1, 2)));  // took one, one more came
  EXPECT_TRUE(step(policy, progress(true, 2, 0, 3)));
  EXPECT_EQ(policy.at_last_kick.scans_accepted, 2u);
  EXPECT_FALSE(step(policy, progress(true, 2, 0, 4)));
  EXPECT_EQ(policy.kicks, 1u);
}

TEST_F(FwWatchdog, TimeoutMustCoverFourScanPeriods) {
  EXPECT_EQ(fw_watchdog_check_timeout(FW_WATCHDOG_TIMEOUT_US, 5000), FW_OK);
  EXPECT_EQ(fw_watchdog_check_timeout(20000, 5000), FW_OK);
  EXPECT_EQ(fw_watchdog_check_timeout(19999, 5000), FW_ERR_ARG);
  EXPECT_EQ(fw_watchdog_check_timeout(FW_WATCHDOG_TIMEOUT_US, 50000), FW_ERR_ARG) << "20 Hz needs 200 ms";
  EXPECT_EQ(fw_watchdog_check_timeout(100000, 0), FW_ERR_ARG);
}

}  // namespace
