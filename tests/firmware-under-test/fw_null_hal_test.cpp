// The null HAL backend models nothing and says so; the firmware stops at hal_init with its code.
#include <array>
#include <cstdint>

#include <gtest/gtest.h>

#include "fw_main.h"
#include "hal.h"

namespace {

TEST(FwNullHal, EveryCallIsUnsupported) {
  EXPECT_EQ(hal_init(), HAL_ERR_UNSUPPORTED);
  EXPECT_EQ(hal_time_ns(), 0u);
  EXPECT_EQ(hal_adc_start_scan(5000, nullptr), HAL_ERR_UNSUPPORTED);
  EXPECT_EQ(hal_adc_stop(), HAL_ERR_UNSUPPORTED);
  EXPECT_EQ(hal_dac_write(0, 128), HAL_ERR_UNSUPPORTED);
  const std::array<std::uint8_t, 4> bytes{1, 2, 3, 4};
  EXPECT_EQ(hal_uart_write(bytes.data(), bytes.size()), 0u);
  EXPECT_EQ(hal_uart_tx_free(), 0u);
  EXPECT_EQ(hal_uart_baud(), 0u);
  EXPECT_EQ(hal_wait_for_event(), HAL_STOP);
}

TEST(FwNullHal, FirmwareReturnsTheInitError) {
  EXPECT_EQ(fw_main(), HAL_ERR_UNSUPPORTED);
  fw_counters_t counters{};
  fw_read_counters(&counters);
  EXPECT_EQ(counters.packets_built, 0u);
}

TEST(FwNullHalDeathTest, AssertHookDoesNotReturn) {
  EXPECT_DEATH(hal_assert_failed("file.c", 1, "false"), "");
}

}  // namespace
