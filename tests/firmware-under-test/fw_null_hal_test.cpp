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
  EXPECT_EQ(hal_watchdog_start(100000), HAL_ERR_UNSUPPORTED);
  hal_watchdog_kick();
  EXPECT_EQ(hal_reset_cause(), HAL_RESET_POWER_ON);
  EXPECT_EQ(hal_reset(), HAL_ERR_UNSUPPORTED);
  size_t retained = 99;
  EXPECT_EQ(hal_retained_ram(&retained), nullptr);
  EXPECT_EQ(retained, 0u);
  std::array<std::uint8_t, 4> buffer{};
  EXPECT_EQ(hal_nvm_size(), 0u);
  EXPECT_EQ(hal_nvm_read(0, buffer.data(), buffer.size()), HAL_ERR_UNSUPPORTED);
  EXPECT_EQ(hal_nvm_write(0, bytes.data(), bytes.size()), HAL_ERR_UNSUPPORTED);
  EXPECT_EQ(hal_uart_read(buffer.data(), buffer.size()), 0u);
  EXPECT_EQ(hal_uart_tx_idle(), 1);
  std::uint16_t mv = 0;
  EXPECT_EQ(hal_battery_mv(&mv), HAL_ERR_UNSUPPORTED);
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
