// A scripted HAL for firmware tests: the test decides what each hal_wait_for_event delivers (scans via
// the registered ISR, time steps, UART drain), and the fake records what the firmware did.
#pragma once

#include <array>
#include <deque>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "hal.h"

namespace fake_hal {

using Scan = std::array<std::uint16_t, HAL_ADC_CHANNELS>;

// Deterministic, varied 12-bit codes: every channel of every scan differs.
Scan pattern_scan(std::uint32_t scan_index);

struct Device {
  // ---- set by the test before fw_main ----
  std::uint64_t now_ns = 1'000'000'000;     // device time; scans advance it by the scan period
  std::size_t uart_fifo_bytes = 1u << 20;   // transmit FIFO capacity
  std::size_t uart_drain_bytes_per_event = std::numeric_limits<std::size_t>::max();  // line rate
  std::uint32_t events_before_stop = 0;     // hal_wait_for_event returns HAL_OK this many times
  hal_status_t final_status = HAL_STOP;     // then this
  hal_status_t init_status = HAL_OK;
  hal_status_t dac_status = HAL_OK;
  // What event number i delivers; by default one scan.
  std::function<void(Device&, std::uint32_t event_index)> on_event = [](Device& d, std::uint32_t) {
    d.deliver_scan();
  };
  std::function<Scan(std::uint32_t scan_index)> scan_codes = pattern_scan;
  std::vector<std::uint8_t> nvm = std::vector<std::uint8_t>(1024, 0xFF);  // erased flash
  hal_status_t nvm_write_status = HAL_OK;
  std::deque<std::uint8_t> uart_rx;          // bytes the "PC" sent, read by hal_uart_read
  hal_reset_cause_t reset_cause = HAL_RESET_POWER_ON;
  std::array<std::uint8_t, 32> retained{};   // survives warm_reset(), not reset()
  std::uint16_t battery_mv = 3700;
  bool watchdog_enforced = true;             // an expired watchdog ends fw_main (as HAL_STOP)

  // ---- recorded ----
  int init_calls = 0;
  std::vector<std::pair<std::uint8_t, std::uint8_t>> dac_writes;  // (channel, code)
  std::uint32_t scan_period_us = 0;
  hal_adc_scan_isr_t isr = nullptr;
  std::vector<std::uint8_t> uart_bytes;  // every byte the FIFO took, in order
  std::size_t uart_fifo_level = 0;
  std::uint32_t events = 0;
  std::uint32_t scans_delivered = 0;
  std::vector<std::uint64_t> scan_times_ns;  // time of each delivered scan's interrupt
  std::vector<std::string> assert_failures;
  std::uint32_t watchdog_timeout_us = 0;     // 0: not started
  std::uint64_t watchdog_started_ns = 0;
  std::vector<std::uint64_t> watchdog_kicks_ns;
  std::uint64_t watchdog_expired_at_ns = 0;  // 0: never expired
  bool reset_requested = false;
  std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> nvm_writes;

  // Advances time by one scan period and runs the scan ISR with the next pattern codes.
  void deliver_scan(std::uint32_t flags = 0);
};

Device& device();
// A fresh device (power-up); call before each fw_main.
Device& reset();
// A warm reset: a fresh device that keeps the retained RAM and the NVM, with the given cause.
Device& warm_reset(hal_reset_cause_t cause);

}  // namespace fake_hal
