#include "fake_hal.hpp"

#include <algorithm>

#include <gtest/gtest.h>

namespace fake_hal {

Scan pattern_scan(std::uint32_t scan_index) {
  Scan scan{};
  for (std::size_t channel = 0; channel < scan.size(); ++channel) {
    scan[channel] = static_cast<std::uint16_t>((scan_index * 97u + channel * 613u + 0x5A5u) & 0xFFFu);
  }
  return scan;
}

namespace {
Device the_device;
}

Device& device() { return the_device; }

Device& reset() {
  the_device = Device{};
  return the_device;
}

Device& warm_reset(hal_reset_cause_t cause) {
  const auto retained = the_device.retained;
  const auto nvm = the_device.nvm;
  the_device = Device{};
  the_device.retained = retained;
  the_device.nvm = nvm;
  the_device.reset_cause = cause;
  return the_device;
}

void Device::deliver_scan(std::uint32_t flags) {
  ASSERT_NE(isr, nullptr) << "a scan before hal_adc_start_scan";
  now_ns += std::uint64_t{scan_period_us} * 1000u;
  const Scan codes = scan_codes(scans_delivered++);
  scan_times_ns.push_back(now_ns);
  isr(codes.data(), flags);
}

}  // namespace fake_hal


extern "C" {

hal_status_t hal_init(void) {
  ++fake_hal::device().init_calls;
  return fake_hal::device().init_status;
}

uint64_t hal_time_ns(void) { return fake_hal::device().now_ns; }

hal_status_t hal_adc_start_scan(uint32_t period_us, hal_adc_scan_isr_t isr) {
  fake_hal::device().scan_period_us = period_us;
  fake_hal::device().isr = isr;
  return HAL_OK;
}

hal_status_t hal_adc_stop(void) { return HAL_OK; }

hal_status_t hal_dac_write(uint8_t channel, uint8_t code) {
  fake_hal::device().dac_writes.emplace_back(channel, code);
  return fake_hal::device().dac_status;
}

size_t hal_uart_write(const uint8_t* data, size_t len) {
  auto& d = fake_hal::device();
  const size_t taken = std::min(len, d.uart_fifo_bytes - d.uart_fifo_level);
  d.uart_bytes.insert(d.uart_bytes.end(), data, data + taken);
  d.uart_fifo_level += taken;
  return taken;
}

size_t hal_uart_tx_free(void) {
  auto& d = fake_hal::device();
  return d.uart_fifo_bytes - d.uart_fifo_level;
}

uint32_t hal_uart_baud(void) { return 57600; }

int hal_uart_tx_idle(void) { return fake_hal::device().uart_fifo_level == 0 ? 1 : 0; }

hal_status_t hal_wait_for_event(void) {
  auto& d = fake_hal::device();
  if (d.watchdog_timeout_us != 0 && d.watchdog_enforced && d.watchdog_expired_at_ns == 0) {
    const std::uint64_t last = d.watchdog_kicks_ns.empty() ? 0 : d.watchdog_kicks_ns.back();
    const std::uint64_t deadline = std::max(last, d.watchdog_started_ns) + std::uint64_t{d.watchdog_timeout_us} * 1000u;
    if (d.now_ns >= deadline) d.watchdog_expired_at_ns = deadline;
  }
  if (d.watchdog_expired_at_ns != 0 || d.reset_requested) return HAL_STOP;  // the MCU resets: fw_main ends
  if (d.events >= d.events_before_stop) {
    return d.final_status;
  }
  d.uart_fifo_level -= std::min(d.uart_fifo_level, d.uart_drain_bytes_per_event);
  d.on_event(d, d.events++);
  return HAL_OK;
}

hal_status_t hal_watchdog_start(uint32_t timeout_us) {
  auto& d = fake_hal::device();
  d.watchdog_timeout_us = timeout_us;
  d.watchdog_started_ns = d.now_ns;
  return HAL_OK;
}

void hal_watchdog_kick(void) { fake_hal::device().watchdog_kicks_ns.push_back(fake_hal::device().now_ns); }

hal_reset_cause_t hal_reset_cause(void) { return fake_hal::device().reset_cause; }

hal_status_t hal_reset(void) {
  fake_hal::device().reset_requested = true;
  return HAL_OK;
}

void* hal_retained_ram(size_t* bytes) {
  *bytes = fake_hal::device().retained.size();
  return fake_hal::device().retained.data();
}

size_t hal_nvm_size(void) { return fake_hal::device().nvm.size(); }

hal_status_t hal_nvm_read(uint32_t offset, uint8_t* buffer, size_t len) {
  auto& d = fake_hal::device();
  if (offset > d.nvm.size() || len > d.nvm.size() - offset) return HAL_ERR_ARG;
  std::copy_n(d.nvm.begin() + offset, len, buffer);
  return HAL_OK;
}

hal_status_t hal_nvm_write(uint32_t offset, const uint8_t* data, size_t len) {
  auto& d = fake_hal::device();
  if (offset > d.nvm.size() || len > d.nvm.size() - offset) return HAL_ERR_ARG;
  if (d.nvm_write_status != HAL_OK) return d.nvm_write_status;
  std::copy_n(data, len, d.nvm.begin() + offset);
  d.nvm_writes.emplace_back(offset, std::vector<std::uint8_t>(data, data + len));
  return HAL_OK;
}

size_t hal_uart_read(uint8_t* buffer, size_t capacity) {
  auto& d = fake_hal::device();
  size_t n = 0;
  while (n < capacity && !d.uart_rx.empty()) {
    buffer[n++] = d.uart_rx.front();
    d.uart_rx.pop_front();
  }
  return n;
}

hal_status_t hal_battery_mv(uint16_t* millivolts) {
  *millivolts = fake_hal::device().battery_mv;
  return HAL_OK;
}

void hal_assert_failed(const char* file, int line, const char* expression) {
  auto& d = fake_hal::device();
  d.assert_failures.push_back(std::string(file) + ":" + std::to_string(line) + ": " + expression);
  ADD_FAILURE() << "FW_ASSERT failed: " << d.assert_failures.back();
}

}  // extern "C"
