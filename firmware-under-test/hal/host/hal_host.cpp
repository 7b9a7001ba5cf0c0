#include "hil/firmware_host/hal_host.hpp"

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "hil/transport/node.hpp"
#include "hil/transport/serial_timing.hpp"

extern "C" {
#include "fw_main.h"
#include "hal.h"
}

namespace {

using namespace std::chrono_literals;

// The MCU's UART transmit FIFO (bytes not yet shifted out count against it).
constexpr size_t kUartFifoBytes = 64;
constexpr uint32_t kDefaultUartBaud = 57600;

// One firmware per process, as on the chip: the HAL's state is the board's state.
struct Board {
  std::optional<hil::transport::Link> link;
  std::string name = "firmware";
  hil::transport::FaultPlan faults;
  bool ready_sent = false;
  bool step_open = false;
  uint64_t time_ns = 0;
  hal_adc_scan_isr_t adc_isr = nullptr;
  hil::v1::FirmwareStep step;  // the quantum being delivered
  int next_scan = 0;
  hil::v1::FirmwareOutput output;  // what the firmware did in the current quantum
  // UART: the current back-to-back run of bytes on the line.
  uint32_t uart_baud = kDefaultUartBaud;
  int64_t uart_run_start_ns = 0;
  uint64_t uart_run_bytes = 0;
  hil::v1::UartChunk* uart_chunk = nullptr;  // chunk of `output` that the run is appending to
};

Board board;

void reset_board() {
  std::optional<hil::transport::Link> link = std::move(board.link);
  std::string name = board.name;
  board = Board{};
  board.link = std::move(link);
  board.name = name;
}

uint64_t uart_pending_bytes() {
  const uint64_t done = hil::transport::serial_bytes_done(board.uart_run_start_ns,
                                                          static_cast<int64_t>(board.time_ns), board.uart_baud);
  return done >= board.uart_run_bytes ? 0 : board.uart_run_bytes - done;
}

void send(const hil::v1::Frame& frame) { board.link->send(frame); }

void flush_output() {
  hil::v1::Frame frame;
  board.output.set_t_end_ns(board.step.t_end_ns());
  frame.mutable_firmware_output()->Swap(&board.output);
  send(frame);
  board.output.Clear();
  board.uart_chunk = nullptr;
}

// Blocks for the next frame of the harness.
hil::v1::Frame next_frame() {
  for (;;) {
    if (auto frame = board.link->receive(1000ms)) return std::move(*frame);
  }
}

}  // namespace

namespace hil::firmware_host {

void attach(hil::transport::Link link, std::string node_name) {
  board = Board{};
  board.link.emplace(std::move(link));
  board.name = std::move(node_name);
}

int run_firmware() {
  const int code = fw_main();
  board = Board{};
  return code;
}

}  // namespace hil::firmware_host

extern "C" {

hal_status_t hal_init(void) {
  if (!board.link) return HAL_ERR_IO;
  reset_board();
  try {
    hil::transport::handshake(*board.link, {hil::v1::NODE_KIND_FIRMWARE, board.name}, 30s);
    const hil::v1::Frame frame = next_frame();
    if (!frame.has_configure() || !frame.configure().has_firmware()) {
      send(hil::transport::error_frame(board.name, HAL_ERR_IO, "expected Configure with FirmwareConfig", 0));
      return HAL_ERR_IO;
    }
    board.faults.load(frame.configure().faults());
    if (frame.configure().firmware().uart_baud() != 0) board.uart_baud = frame.configure().firmware().uart_baud();
  } catch (const hil::transport::TransportError&) {
    return HAL_ERR_IO;
  }
  return HAL_OK;
}

uint64_t hal_time_ns(void) { return board.time_ns; }

hal_status_t hal_adc_start_scan(uint32_t period_us, hal_adc_scan_isr_t isr) {
  if (period_us == 0 || isr == nullptr) return HAL_ERR_ARG;
  board.adc_isr = isr;
  auto* config = board.output.add_adc_config();
  config->set_t_ns(static_cast<int64_t>(board.time_ns));
  config->set_enabled(true);
  config->set_scan_period_ns(static_cast<int64_t>(period_us) * 1000);
  return HAL_OK;
}

hal_status_t hal_adc_stop(void) {
  auto* config = board.output.add_adc_config();
  config->set_t_ns(static_cast<int64_t>(board.time_ns));
  config->set_enabled(false);
  return HAL_OK;
}

hal_status_t hal_dac_write(uint8_t channel, uint8_t code) {
  if (channel >= HAL_DAC_CHANNELS) return HAL_ERR_ARG;
  auto* write = board.output.add_dac();
  write->set_t_ns(static_cast<int64_t>(board.time_ns));
  write->set_channel(channel);
  write->set_code(code);
  return HAL_OK;
}

size_t hal_uart_tx_free(void) {
  const uint64_t pending = uart_pending_bytes();
  return pending >= kUartFifoBytes ? 0 : kUartFifoBytes - pending;
}

uint32_t hal_uart_baud(void) { return board.uart_baud; }

size_t hal_uart_write(const uint8_t* data, size_t len) {
  const size_t accepted = std::min(len, hal_uart_tx_free());
  if (accepted < len) board.output.set_uart_bytes_rejected(board.output.uart_bytes_rejected() + (len - accepted));
  if (accepted == 0) return 0;
  if (uart_pending_bytes() == 0) {
    // The line is idle: a new run starts now.
    board.uart_run_start_ns = static_cast<int64_t>(board.time_ns);
    board.uart_run_bytes = 0;
    board.uart_chunk = nullptr;
  }
  if (board.uart_chunk == nullptr) {
    board.uart_chunk = board.output.add_uart();
    const int64_t start_ns = board.uart_run_bytes == 0
        ? board.uart_run_start_ns
        : hil::transport::serial_byte_end_ns(board.uart_run_start_ns, board.uart_run_bytes - 1, board.uart_baud);
    board.uart_chunk->set_t_first_byte_ns(start_ns);
  }
  board.uart_chunk->mutable_data()->append(reinterpret_cast<const char*>(data), accepted);
  board.uart_run_bytes += accepted;
  return accepted;
}

hal_status_t hal_wait_for_event(void) {
  if (!board.link) return HAL_ERR_IO;
  try {
    if (!board.ready_sent) {
      // Boot is over: what the firmware did while booting goes back with Ready.
      hil::v1::Frame ready;
      board.output.set_t_end_ns(0);
      ready.mutable_ready()->mutable_boot()->Swap(&board.output);
      send(ready);
      board.output.Clear();
      board.uart_chunk = nullptr;
      board.ready_sent = true;
    }
    for (;;) {
      if (board.step_open && board.next_scan < board.step.scans_size()) {
        const auto& scan = board.step.scans(board.next_scan++);
        board.time_ns = static_cast<uint64_t>(scan.done_t_ns());
        uint16_t codes[HAL_ADC_CHANNELS] = {};
        for (int i = 0; i < scan.codes_size() && i < static_cast<int>(HAL_ADC_CHANNELS); ++i) {
          codes[i] = static_cast<uint16_t>(scan.codes(i));
        }
        if (board.adc_isr != nullptr) board.adc_isr(codes, scan.overrun() ? HAL_ADC_FLAG_OVERRUN : 0u);
        return HAL_OK;
      }
      if (board.step_open) {
        board.time_ns = static_cast<uint64_t>(board.step.t_end_ns());
        flush_output();
        board.step_open = false;
      }
      hil::v1::Frame frame = next_frame();
      if (frame.has_stop()) {
        hil::v1::Frame stopped;
        stopped.mutable_stopped()->set_t_ns(static_cast<int64_t>(board.time_ns));
        send(stopped);
        return HAL_STOP;
      }
      if (!frame.has_firmware_step()) {
        send(hil::transport::error_frame(board.name, HAL_ERR_IO, "expected FirmwareStep or Stop",
                                         static_cast<int64_t>(board.time_ns)));
        return HAL_ERR_IO;
      }
      if (board.faults.due(frame.firmware_step().t_end_ns())) {
        for (;;) next_frame();  // an injected hang: answer nothing until the link goes away
      }
      board.step.Swap(frame.mutable_firmware_step());
      board.next_scan = 0;
      board.step_open = true;
    }
  } catch (const hil::transport::TransportError&) {
    return HAL_ERR_IO;
  }
}

void hal_assert_failed(const char* file, int line, const char* expression) {
  const std::string what = std::string("firmware assertion failed: ") + expression + " at " + file + ":" +
                           std::to_string(line);
  std::fprintf(stderr, "%s\n", what.c_str());
  if (board.link) {
    try {
      send(hil::transport::error_frame(board.name, -100, what, static_cast<int64_t>(board.time_ns)));
    } catch (...) {
    }
  }
  std::abort();
}

}  // extern "C"
