// Plausibility checks on synthetic scans: clean data (noise and motion) raises nothing; stuck, rail,
// out-of-range and noisy channels raise their bits after exactly the documented number of scans.
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "fake_hal.hpp"
#include "fw_error.h"
#include "fw_fault_flags.h"
#include "fw_packet.h"
#include "fw_plausibility.h"

namespace {

using Scan = std::array<std::uint16_t, HAL_ADC_CHANNELS>;

// Clean data: accelerometers and gyros around mid with noise of sigma codes and a 1 Hz motion of
// motion_codes amplitude; the temperature constant (no noise, as in the paper profile).
class Source {
 public:
  explicit Source(double sigma = 0.8, double motion_codes = 1000.0, unsigned seed = 3)
      : sigma_(sigma), motion_(motion_codes), random_(seed) {}
  Scan next() {
    Scan s{};
    const double phase = 2.0 * M_PI * 1.0 * static_cast<double>(k_++) * 0.005;  // 1 Hz at 200 Hz
    std::normal_distribution<double> noise(0.0, sigma_);
    for (unsigned ch = 0; ch < 6; ++ch) {
      const double v = 2047.5 + motion_ * std::sin(phase + ch) + noise(random_);
      s[ch] = static_cast<std::uint16_t>(std::clamp(std::lround(v), 0L, 4095L));
    }
    s[FW_CHANNEL_TEMPERATURE] = 2047;
    return s;
  }

 private:
  double sigma_;
  double motion_;
  std::mt19937 random_;
  std::uint64_t k_ = 0;
};

class FwPlausibility : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_hal::reset();
    fw_plaus_default_config(&config);
    ASSERT_EQ(fw_plaus_validate_config(&config), FW_OK);
    fw_plaus_reset(&state, &config);
  }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }
  std::uint16_t update(const Scan& s) { return fw_plaus_update(&state, s.data()); }

  fw_plaus_config_t config;
  fw_plaus_state_t state;
};

TEST_F(FwPlausibility, CleanDataRaisesNothing) {
  Source source;
  for (int k = 0; k < 4000; ++k) {  // 20 s
    ASSERT_EQ(update(source.next()), 0u) << "scan " << k;
  }
  EXPECT_EQ(fw_plaus_take_latched(&state), 0u);
}

TEST_F(FwPlausibility, FullScaleMotionIsNotNoise) {
  Source source(0.8, 1500.0);  // +-1500 codes at 1 Hz: 273 deg/s on a gyro
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(update(source.next()), 0u) << "scan " << k;
  }
}

TEST_F(FwPlausibility, StuckChannelAfterExactlyNScans) {
  Source source(0.8, 0.0);  // at rest: a frozen converter holds a code near the signal's
  for (int k = 0; k < 10; ++k) update(source.next());
  for (int k = 1; k <= 200; ++k) {
    Scan s = source.next();
    s[FW_CHANNEL_GYRO_Y] = 2047;
    const std::uint16_t flags = update(s);
    if (k < 200) {
      ASSERT_EQ(flags, 0u) << k;
    } else {
      EXPECT_EQ(flags, FW_FAULT_PLAUSIBILITY | FW_FAULT_STUCK | FW_FAULT_CHANNEL(FW_CHANNEL_GYRO_Y));
      EXPECT_EQ(fw_plaus_channel_faults(&state, FW_CHANNEL_GYRO_Y), FW_PLAUS_STUCK);
    }
  }
  // It clears when the code moves again, but the latch keeps it for the next status packet.
  Scan moved = source.next();
  moved[FW_CHANNEL_GYRO_Y] = 2048;
  EXPECT_EQ(update(moved), 0u);
  EXPECT_EQ(fw_plaus_take_latched(&state), FW_FAULT_PLAUSIBILITY | FW_FAULT_STUCK | FW_FAULT_CHANNEL(4));
  EXPECT_EQ(fw_plaus_take_latched(&state), 0u);
}

TEST_F(FwPlausibility, ConstantTemperatureIsNotStuck) {
  Scan s{};
  s.fill(0);
  std::mt19937 random(5);
  for (int k = 0; k < 2000; ++k) {
    for (unsigned ch = 0; ch < 6; ++ch) s[ch] = static_cast<std::uint16_t>(2000 + random() % 3);
    s[FW_CHANNEL_TEMPERATURE] = 2100;
    ASSERT_EQ(update(s), 0u) << k;
  }
}

TEST_F(FwPlausibility, RailAfterExactlyNScansAlsoOutOfRange) {
  Source source;
  for (int k = 0; k < 10; ++k) update(source.next());
  for (int k = 1; k <= 10; ++k) {
    Scan s = source.next();
    s[FW_CHANNEL_ACC_X] = 41;  // the low rail, 0.05 V
    const std::uint16_t flags = update(s);
    if (k < 10) {
      ASSERT_EQ(flags, 0u) << k;
    } else {
      EXPECT_EQ(flags, FW_FAULT_PLAUSIBILITY | FW_FAULT_RAIL | FW_FAULT_OUT_OF_RANGE | FW_FAULT_CHANNEL(0));
    }
  }
  fw_plaus_reset(&state, &config);
  for (int k = 1; k <= 10; ++k) {
    Scan s = source.next();
    s[FW_CHANNEL_TEMPERATURE] = 4095;  // high rail
    update(s);
  }
  EXPECT_EQ(fw_plaus_channel_faults(&state, FW_CHANNEL_TEMPERATURE), FW_PLAUS_RAIL | FW_PLAUS_OUT_OF_RANGE);
}

TEST_F(FwPlausibility, OutOfRangeWithoutRail) {
  Source source;
  for (int k = 1; k <= 10; ++k) {
    Scan s = source.next();
    s[FW_CHANNEL_ACC_Z] = 3900;  // 2.29 g: beyond the sensor's +-2 g + 10 %, below the rail
    s[FW_CHANNEL_GYRO_X] = 200;  // -339 deg/s
    update(s);
  }
  EXPECT_EQ(fw_plaus_channel_faults(&state, FW_CHANNEL_ACC_Z), FW_PLAUS_OUT_OF_RANGE);
  EXPECT_EQ(fw_plaus_channel_faults(&state, FW_CHANNEL_GYRO_X), FW_PLAUS_OUT_OF_RANGE);
  EXPECT_EQ(fw_plaus_take_latched(&state), FW_FAULT_PLAUSIBILITY | FW_FAULT_OUT_OF_RANGE |
                                               FW_FAULT_CHANNEL(FW_CHANNEL_ACC_Z) | FW_FAULT_CHANNEL(FW_CHANNEL_GYRO_X));
  // An isolated excursion shorter than range_scans is not a fault.
  fw_plaus_reset(&state, &config);
  for (int k = 0; k < 100; ++k) {
    Scan s = source.next();
    if (k % 10 < 9) s[FW_CHANNEL_ACC_Y] = 100;
    ASSERT_EQ(update(s) & FW_FAULT_OUT_OF_RANGE, 0u) << k;
  }
}

TEST_F(FwPlausibility, NoisyChannelAtTheEndOfTheWindow) {
  Source clean;
  Source noisy(10.0, 1000.0, 9);  // sigma 10 codes: 1.8 deg/s on a gyro
  std::uint16_t flags = 0;
  int first_flag = -1;
  for (int k = 0; k < 400; ++k) {
    Scan s = clean.next();
    s[FW_CHANNEL_GYRO_Z] = noisy.next()[FW_CHANNEL_GYRO_Z];
    flags = update(s);
    if (flags != 0 && first_flag < 0) first_flag = k;
  }
  // The first window holds the d2 of scans 2 .. 201 (200 values): decided at scan index 201.
  EXPECT_EQ(first_flag, 201);
  EXPECT_EQ(flags, FW_FAULT_PLAUSIBILITY | FW_FAULT_NOISY | FW_FAULT_CHANNEL(FW_CHANNEL_GYRO_Z));
  // The window decided at scan 401 still holds noisy scans; the one at 601 is clean and clears it.
  for (int k = 400; k <= 600; ++k) {
    flags = update(clean.next());
    if (k == 600) {
      EXPECT_NE(flags, 0u);
    }
  }
  flags = update(clean.next());
  EXPECT_EQ(flags, 0u);
}

TEST_F(FwPlausibility, NoiseEstimateMatchesWhiteNoiseVariance) {
  // Noise limit just below and just above sigma^2 = 36: the estimate sum(d2^2) / 6n is unbiased.
  for (float limit : {30.0f, 44.0f}) {
    for (auto& c : config.channel) {
      c.noise_limit_codes2 = limit;
      c.noise_window_scans = 1000;
      c.stuck_scans = 0;
    }
    fw_plaus_reset(&state, &config);
    Source source(6.0, 0.0, 21);
    std::uint16_t flags = 0;
    for (int k = 0; k < 1002; ++k) flags = update(source.next());
    if (limit < 36.0f) {
      EXPECT_NE(flags & FW_FAULT_NOISY, 0u) << limit;
    } else {
      EXPECT_EQ(flags & FW_FAULT_NOISY, 0u) << limit;
    }
  }
}

TEST_F(FwPlausibility, DisabledChecksNeverFire) {
  for (auto& c : config.channel) {
    c.stuck_scans = 0;
    c.rail_scans = 0;
    c.range_scans = 0;
    c.noise_window_scans = 0;
  }
  fw_plaus_reset(&state, &config);
  Scan s{};
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(update(s), 0u);
}

TEST_F(FwPlausibility, InconsistentConfigIsRefused) {
  auto bad = config;
  bad.channel[2].rail_low_code = 4050;
  EXPECT_EQ(fw_plaus_validate_config(&bad), FW_ERR_ARG);
  bad = config;
  bad.channel[6].range_low_code = bad.channel[6].range_high_code;
  EXPECT_EQ(fw_plaus_validate_config(&bad), FW_ERR_ARG);
  bad = config;
  bad.channel[1].noise_window_scans = 2;
  EXPECT_EQ(fw_plaus_validate_config(&bad), FW_ERR_ARG);
  bad = config;
  bad.channel[1].noise_limit_codes2 = -1.0f;
  EXPECT_EQ(fw_plaus_validate_config(&bad), FW_ERR_ARG);
  EXPECT_EQ(fw_plaus_validate_config(nullptr), FW_ERR_ARG);
}

TEST_F(FwPlausibility, FaultBitsAreDistinct) {
  const std::uint16_t all[] = {FW_FAULT_NVM_INVALID, FW_FAULT_WATCHDOG_RESET, FW_FAULT_THERMAL_SATURATED,
                               FW_FAULT_PLAUSIBILITY, FW_FAULT_STUCK, FW_FAULT_RAIL, FW_FAULT_OUT_OF_RANGE,
                               FW_FAULT_NOISY, FW_FAULT_THERMAL_OUT_OF_RANGE};
  std::uint32_t seen = FW_FAULT_CHANNEL_MASK;
  for (auto bit : all) {
    EXPECT_EQ(seen & bit, 0u) << bit;
    seen |= bit;
  }
  EXPECT_EQ(seen, 0xFFFFu);
  for (unsigned ch = 0; ch < HAL_ADC_CHANNELS; ++ch) {
    EXPECT_EQ(FW_FAULT_CHANNEL(ch) & ~FW_FAULT_CHANNEL_MASK, 0u);
  }
}

}  // namespace
