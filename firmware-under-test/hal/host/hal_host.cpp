#include "hil/firmware_host/hal_host.hpp"

#include <algorithm>
#include <array>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hil/firmware_host/fault_injector.hpp"
#include "hil/transport/node.hpp"
#include "hil/transport/serial_timing.hpp"

extern "C" {
#include "fw_main.h"
#include "hal.h"
}

namespace {

using namespace std::chrono_literals;
using hil::firmware_host::FaultInjector;
using hil::firmware_host::McuClock;

// The MCU's UART transmit FIFO (bytes not yet shifted out count against it).
constexpr size_t kUartFifoBytes = 64;
constexpr uint32_t kDefaultUartBaud = 57600;
// The UART receiver's FIFO; a byte that finds it full is lost and counted (an overrun).
constexpr size_t kUartRxFifoBytes = 16;
// The flash page the NVM image lives in (docs/firmware.md: the image is 368 bytes).
constexpr size_t kNvmBytes = 1024;
constexpr int64_t kNever = std::numeric_limits<int64_t>::max();

// One firmware per process, as on the chip: the HAL's state is the board's state.
struct Board {
  std::optional<hil::transport::Link> link;
  hil::transport::Context* context = nullptr;  // the link's, when the firmware may fork (a process node)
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
  // UART receiver: bytes on their way (arrival time at the stop bit), and the FIFO the firmware reads.
  std::deque<std::pair<int64_t, uint8_t>> rx_arriving;
  std::deque<uint8_t> rx_fifo;
  // NVM: a RAM copy of the flash page, written through to the file.
  std::string nvm_file;
  std::vector<uint8_t> nvm = std::vector<uint8_t>(kNvmBytes, 0xFF);
  uint32_t battery_mv = 0;
  // Watchdog, in the MCU's own time: a reset when its time reaches the deadline without a kick.
  bool watchdog_running = false;
  int64_t watchdog_timeout_ns = 0;
  int64_t watchdog_deadline_ns = kNever;
  // The ADC timer as the MCU runs it (its period in the MCU's time, its last update event in true time),
  // so that a change of the MCU's clock re-times it.
  bool adc_running = false;
  int64_t adc_local_period_ns = 0;
  int64_t adc_last_update_ns = 0;
  // Injected faults (fault_injector.hpp) and the MCU's clock they may put off; the UART's bytes are timed
  // in the MCU's time. Once the clock has been off, each write is its own chunk, timed exactly.
  FaultInjector faults_injected;
  google::protobuf::RepeatedPtrField<hil::v1::FaultRejected> faults_rejected;
  McuClock clock;
  bool clock_was_off = false;
  bool powered_off = false;  // a brown-out holds the MCU in reset
  // Resets: what survives one (warm), and where fw_main is restarted from.
  bool warm = false;
  hal_reset_cause_t reset_cause = HAL_RESET_POWER_ON;
  std::array<uint8_t, 32> retained{};
  bool reset_pending = false;
};

Board board;
// Where fw_main is restarted from after a reset; outside Board, which a power-up clears.
std::jmp_buf restart_point;

void reset_board() {
  std::optional<hil::transport::Link> link = std::move(board.link);
  hil::transport::Context* context = board.context;
  std::string name = board.name;
  board = Board{};
  board.link = std::move(link);
  board.context = context;
  board.name = name;
}

void load_nvm() {
  board.nvm.assign(kNvmBytes, 0xFF);
  if (board.nvm_file.empty()) return;
  std::ifstream in(board.nvm_file, std::ios::binary);
  if (!in) return;  // no file: the flash is erased
  in.read(reinterpret_cast<char*>(board.nvm.data()), static_cast<std::streamsize>(board.nvm.size()));
}

bool store_nvm(uint32_t offset, size_t len) {
  if (board.nvm_file.empty()) return true;  // RAM only
  std::fstream out(board.nvm_file, std::ios::binary | std::ios::in | std::ios::out);
  if (!out) {
    out.open(board.nvm_file, std::ios::binary | std::ios::out | std::ios::trunc);
    if (!out) return false;
    out.write(reinterpret_cast<const char*>(board.nvm.data()), static_cast<std::streamsize>(board.nvm.size()));
    return static_cast<bool>(out);
  }
  out.seekp(offset);
  out.write(reinterpret_cast<const char*>(board.nvm.data() + offset), static_cast<std::streamsize>(len));
  return static_cast<bool>(out);
}

// The MCU's own time now (the virtual time unless an oscillator fault puts its clock off).
int64_t local_now_ns() { return board.clock.to_local(static_cast<int64_t>(board.time_ns)); }

uint64_t uart_pending_bytes() {
  const uint64_t done = hil::transport::serial_bytes_done(board.uart_run_start_ns, local_now_ns(), board.uart_baud);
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

// A byte the modem sends at the nominal rate, as the MCU's receiver samples it on its own clock (the
// sender is off by 1 / (1 + e) - 1 relative to it).
uint8_t byte_as_the_mcu_receives(uint8_t byte) {
  const int64_t ppt = board.clock.offset_ppt();
  if (ppt == 0) return byte;
  const int64_t sender_ppt = static_cast<int64_t>(-static_cast<__int128>(ppt) * 1'000'000'000'000 / (1'000'000'000'000 + ppt));
  if (!hil::firmware_host::uart_offset_beyond_8n1_tolerance(sender_ppt)) return byte;
  return hil::firmware_host::uart_byte_as_received(byte, sender_ppt);
}

// The faults that start at t = 0 take effect before the firmware boots (the NVM it reads, the clock it
// starts its timer with), except a brown-out, which the first quantum applies.
void apply_boot_time_faults();

// Waits for the next frame of the harness, for as long as the harness lives.
hil::v1::Frame next_frame() { return hil::transport::await_frame(*board.link); }

}  // namespace

namespace hil::firmware_host {

void attach(hil::transport::Link link, std::string node_name, hil::transport::Context* forkable) {
  board = Board{};
  board.link.emplace(std::move(link));
  board.context = forkable;
  board.name = std::move(node_name);
}

int run_firmware() {
  // A power-on: the startup code zeroes .bss and copies .data. The loader did that for a process that
  // has not run the firmware yet; one that runs it again (in-process runs, one after another) restores
  // it here, so that no byte of an earlier run (a struct's padding, a static no reset writes) is left.
  // (One firmware RAM per process: in-process runs never overlap.)
  static bool has_run = false;
  if (has_run) {
    try {
      FirmwareRam::this_process().restore_power_on();
    } catch (const std::exception& e) {
      std::cerr << board.name << ": cannot restore the firmware's power-on RAM: " << e.what() << "\n";
      board.link.reset();
      return HAL_ERR_IO;
    }
  }
  has_run = true;
  // A watchdog or software reset comes back here (hal_wait_for_event / hal_reset longjmp, from a point
  // where no C++ object is alive) and the firmware boots again, as the MCU would.
  setjmp(restart_point);
  const int code = fw_main();
  reset_board();
  board.link.reset();
  return code;
}

}  // namespace hil::firmware_host

extern "C" {

hal_status_t hal_init(void) {
  if (!board.link) return HAL_ERR_IO;
  if (board.warm) return HAL_OK;  // a warm reset: the link and the run go on
  reset_board();
  try {
    try {
      hil::transport::handshake(*board.link, {hil::v1::NODE_KIND_FIRMWARE, board.name}, 30s);
    } catch (const hil::transport::TransportError& e) {
      std::cerr << board.name << ": " << e.what() << "\n";  // refused, or no harness answered
      return HAL_ERR_IO;
    }
    const hil::v1::Frame frame = next_frame();
    if (frame.has_stop()) {  // a run ended before it was configured (another node failed first)
      hil::v1::Frame stopped;
      stopped.mutable_stopped()->set_t_ns(0);
      send(stopped);
      return HAL_STOP;
    }
    if (!frame.has_configure() || !frame.configure().has_firmware()) {
      send(hil::transport::error_frame(board.name, HAL_ERR_IO, "expected Configure with FirmwareConfig", 0));
      return HAL_ERR_IO;
    }
    board.faults.load(frame.configure().faults());
    const auto& config = frame.configure().firmware();
    if (config.uart_baud() != 0) board.uart_baud = config.uart_baud();
    board.nvm_file = config.nvm_file();
    board.battery_mv = config.battery_mv();
    load_nvm();
    board.faults_injected.load(frame.configure().injected_faults(),
                               {&board.nvm, store_nvm, board.battery_mv, board.uart_baud}, &board.faults_rejected);
    apply_boot_time_faults();
  } catch (const hil::transport::TransportError&) {
    return HAL_ERR_IO;
  }
  return HAL_OK;
}

uint64_t hal_time_ns(void) { return static_cast<uint64_t>(local_now_ns()); }

hal_status_t hal_adc_start_scan(uint32_t period_us, hal_adc_scan_isr_t isr) {
  if (period_us == 0 || isr == nullptr) return HAL_ERR_ARG;
  board.adc_isr = isr;
  board.adc_running = true;
  board.adc_local_period_ns = static_cast<int64_t>(period_us) * 1000;
  board.adc_last_update_ns = static_cast<int64_t>(board.time_ns);
  auto* config = board.output.add_adc_config();
  config->set_t_ns(static_cast<int64_t>(board.time_ns));
  config->set_enabled(true);
  config->set_scan_period_ns(board.clock.true_period_ns(board.adc_local_period_ns));  // the timer counts MCU time
  return HAL_OK;
}

hal_status_t hal_adc_stop(void) {
  board.adc_running = false;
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

int hal_uart_tx_idle(void) { return uart_pending_bytes() == 0 ? 1 : 0; }

size_t hal_uart_write(const uint8_t* data, size_t len) {
  const size_t accepted = std::min(len, hal_uart_tx_free());
  if (accepted < len) board.output.set_uart_bytes_rejected(board.output.uart_bytes_rejected() + (len - accepted));
  if (accepted == 0) return 0;
  if (uart_pending_bytes() == 0) {
    // The line is idle: a new run starts now.
    board.uart_run_start_ns = local_now_ns();
    board.uart_run_bytes = 0;
    board.uart_chunk = nullptr;
  }
  if (board.uart_chunk == nullptr || board.clock_was_off) {
    board.uart_chunk = board.output.add_uart();
    const int64_t start_ns = board.uart_run_bytes == 0
        ? board.uart_run_start_ns
        : hil::transport::serial_byte_end_ns(board.uart_run_start_ns, board.uart_run_bytes - 1, board.uart_baud);
    board.uart_chunk->set_t_first_byte_ns(board.clock.to_true(start_ns));
  }
  if (hil::firmware_host::uart_offset_beyond_8n1_tolerance(board.clock.offset_ppt())) {
    // The modem's receiver, at the nominal rate, samples the bits where its own clock puts them.
    for (size_t i = 0; i < accepted; ++i) {
      board.uart_chunk->mutable_data()->push_back(
          static_cast<char>(hil::firmware_host::uart_byte_as_received(data[i], board.clock.offset_ppt())));
    }
  } else {
    board.uart_chunk->mutable_data()->append(reinterpret_cast<const char*>(data), accepted);
  }
  board.uart_run_bytes += accepted;
  return accepted;
}

}  // extern "C"

namespace {

// The MCU's peripherals stop at virtual time t_ns (a reset, or a brown-out that holds it in reset): the
// ADC timer, the watchdog, the UART receiver; bytes still in the transmit FIFO are lost (and counted).
void stop_peripherals(int64_t t_ns) {
  board.time_ns = static_cast<uint64_t>(t_ns);
  auto* config = board.output.add_adc_config();
  config->set_t_ns(t_ns);
  config->set_enabled(false);
  // The scans the device still delivers in this quantum go to the rebooted firmware once it has restarted
  // the ADC (its boot takes no virtual time); the device re-phases its timer at the next quantum.
  board.adc_isr = nullptr;
  board.adc_running = false;
  uint64_t unsent = uart_pending_bytes();
  // The unsent bytes are the last of the current run; with a clock put off they may span several chunks.
  for (int i = board.output.uart_size() - 1; i >= 0 && unsent > 0 && board.uart_chunk != nullptr; --i) {
    auto* data = board.output.mutable_uart(i)->mutable_data();
    const size_t cut = static_cast<size_t>(std::min<uint64_t>(unsent, data->size()));
    data->resize(data->size() - cut);
    board.output.set_uart_bytes_lost_at_reset(board.output.uart_bytes_lost_at_reset() + cut);
    board.uart_run_bytes -= cut;
    unsent -= cut;
  }
  board.uart_chunk = nullptr;
  board.rx_fifo.clear();
  board.watchdog_running = false;
  board.watchdog_deadline_ns = kNever;
}

hil::v1::FirmwareReset::Cause reset_cause_of(hal_reset_cause_t cause) {
  switch (cause) {
    case HAL_RESET_WATCHDOG: return hil::v1::FirmwareReset::CAUSE_WATCHDOG;
    case HAL_RESET_BROWN_OUT: return hil::v1::FirmwareReset::CAUSE_BROWN_OUT;
    default: return hil::v1::FirmwareReset::CAUSE_SOFTWARE;
  }
}

// The MCU comes out of reset at t_ns and the firmware boots again from fw_main. The caller longjmps once
// nothing of its own is alive.
void reboot(int64_t t_ns, hal_reset_cause_t cause) {
  board.time_ns = static_cast<uint64_t>(t_ns);
  auto* reset = board.output.add_resets();
  reset->set_t_ns(t_ns);
  reset->set_cause(reset_cause_of(cause));
  board.reset_cause = cause;
  board.warm = true;
  board.reset_pending = true;
}

// A reset at t_ns: the peripherals stop and the firmware boots again at once.
void begin_reset(int64_t t_ns, hal_reset_cause_t cause) {
  stop_peripherals(t_ns);
  reboot(t_ns, cause);
}

// The MCU's clock changes rate at t_ns: its time stays continuous, and the running ADC timer's next
// update event comes when the MCU's time reaches it (the device gets the timer re-timed in true time).
void retime_clock(int64_t t_ns) {
  for (const auto& scan : board.step.scans()) {
    if (scan.trigger_t_ns() <= t_ns) board.adc_last_update_ns = std::max(board.adc_last_update_ns, scan.trigger_t_ns());
  }
  const int64_t next_update_local = board.clock.to_local(board.adc_last_update_ns) + board.adc_local_period_ns;
  board.clock.set_offset(t_ns, board.faults_injected.clock_offset_ppt());
  board.clock_was_off = true;
  if (!board.adc_running) return;
  const int64_t period_ns = board.clock.true_period_ns(board.adc_local_period_ns);
  auto* config = board.output.add_adc_config();
  config->set_t_ns(board.clock.to_true(next_update_local) - period_ns);  // the device's next trigger: t + period
  config->set_enabled(true);
  config->set_scan_period_ns(period_ns);
}

void apply_boot_time_faults() {
  if (board.faults_injected.next_edge_ns() != 0) return;
  const auto effects = board.faults_injected.apply_edges(0, board.output.mutable_faults_applied(), false);
  if (effects.clock_changed) retime_clock(0);
}

// Applies the faults' edges due at t_ns. True when the MCU reboots (a brown-out ended).
bool apply_fault_edges(int64_t t_ns) {
  board.time_ns = std::max<uint64_t>(board.time_ns, static_cast<uint64_t>(t_ns));
  const auto effects = board.faults_injected.apply_edges(t_ns, board.output.mutable_faults_applied());
  if (effects.clock_changed) retime_clock(t_ns);
  if (effects.power_lost) {
    stop_peripherals(t_ns);
    board.powered_off = true;
  }
  if (!effects.power_restored) return false;
  // Power-up after a brown-out: RAM (retained RAM too, docs/fault-injection.md) is what the startup
  // code makes of it after a power loss.
  board.powered_off = false;
  board.retained.fill(0);
  board.faults_injected.restore_power_on_ram();
  reboot(t_ns, HAL_RESET_BROWN_OUT);
  return true;
}

// A Fork frame between two quanta (docs/protocol.md, "Forking a run"). The parent has answered Forked;
// the clone takes the Fork's NVM file and faults, as Configure's, and says Ready. False: it cannot fork.
bool fork_board(const hil::v1::Fork& fork) {
  const auto t_ns = static_cast<int64_t>(board.time_ns);
  if (board.context == nullptr) {
    send(hil::transport::error_frame(board.name, HAL_ERR_IO, "an in-process firmware cannot fork", t_ns));
    return false;
  }
  if (!hil::transport::fork_node(fork, t_ns, *board.context, *board.link, {hil::v1::NODE_KIND_FIRMWARE, board.name})) {
    return true;  // the parent: serves on
  }
  board.faults.load(fork.faults());
  board.nvm_file = fork.nvm_file();
  hil::v1::Frame ready;
  board.faults_injected.load(fork.injected_faults(), {&board.nvm, store_nvm, board.battery_mv, board.uart_baud},
                             ready.mutable_ready()->mutable_rejected_faults());
  send(ready);
  return true;
}

// The events of the current quantum in time order: received bytes (an RX interrupt each) and scans; a
// watchdog deadline before the next event resets the MCU instead. HAL_OK: an event was delivered.
hal_status_t next_event() {
  try {
    if (!board.ready_sent) {
      // Boot is over: what the firmware did while booting goes back with Ready.
      hil::v1::Frame ready;
      board.output.set_t_end_ns(0);
      ready.mutable_ready()->mutable_boot()->Swap(&board.output);
      ready.mutable_ready()->mutable_rejected_faults()->Swap(&board.faults_rejected);
      send(ready);
      board.output.Clear();
      board.uart_chunk = nullptr;
      board.ready_sent = true;
    }
    for (;;) {
      if (board.step_open) {
        const int64_t t_end = board.step.t_end_ns();
        const int64_t scan_t = board.next_scan < board.step.scans_size() ? board.step.scans(board.next_scan).done_t_ns() : kNever;
        const int64_t rx_t = !board.rx_arriving.empty() && board.rx_arriving.front().first <= t_end ? board.rx_arriving.front().first : kNever;
        const int64_t event_t = std::min(scan_t, rx_t);
        const int64_t watchdog_t = board.watchdog_running ? board.clock.to_true(board.watchdog_deadline_ns) : kNever;
        const int64_t fault_t = board.faults_injected.next_edge_ns();
        if (fault_t < t_end && fault_t <= event_t && fault_t <= watchdog_t) {
          if (apply_fault_edges(fault_t)) return HAL_OK;
          continue;
        }
        if (watchdog_t <= std::min(event_t, t_end)) {
          begin_reset(watchdog_t, HAL_RESET_WATCHDOG);
          return HAL_OK;
        }
        if (event_t != kNever) {
          board.time_ns = static_cast<uint64_t>(std::max<int64_t>(event_t, static_cast<int64_t>(board.time_ns)));
          if (board.powered_off) {
            // The MCU is held in reset: a received byte is lost like one it did not read in time, and a
            // scan the device still delivers is counted in the brown-out's confirmation.
            if (rx_t <= scan_t) {
              board.rx_arriving.pop_front();
              board.output.set_uart_rx_overrun_bytes(board.output.uart_rx_overrun_bytes() + 1);
            } else {
              ++board.next_scan;
              board.faults_injected.count_scan_lost_powered_off();
            }
            continue;
          }
          if (rx_t <= scan_t) {
            const uint8_t byte = board.rx_arriving.front().second;
            board.rx_arriving.pop_front();
            if (board.rx_fifo.size() >= kUartRxFifoBytes) {
              board.output.set_uart_rx_overrun_bytes(board.output.uart_rx_overrun_bytes() + 1);
            } else {
              board.rx_fifo.push_back(byte_as_the_mcu_receives(byte));
            }
            return HAL_OK;
          }
          const auto& scan = board.step.scans(board.next_scan++);
          if (board.adc_running) board.adc_last_update_ns = std::max(board.adc_last_update_ns, scan.trigger_t_ns());
          uint16_t codes[HAL_ADC_CHANNELS] = {};
          for (int i = 0; i < scan.codes_size() && i < static_cast<int>(HAL_ADC_CHANNELS); ++i) {
            codes[i] = static_cast<uint16_t>(scan.codes(i));
          }
          if (board.adc_isr != nullptr) board.adc_isr(codes, scan.overrun() ? HAL_ADC_FLAG_OVERRUN : 0u);
          return HAL_OK;
        }
        board.time_ns = static_cast<uint64_t>(t_end);
        flush_output();
        board.step_open = false;
      }
      hil::v1::Frame frame = next_frame();
      if (frame.has_fork()) {
        if (!fork_board(frame.fork())) return HAL_ERR_IO;
        continue;
      }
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
      for (const auto& chunk : board.step.uart_rx()) {
        for (size_t i = 0; i < chunk.data().size(); ++i) {
          board.rx_arriving.emplace_back(
              hil::transport::serial_byte_end_ns(chunk.t_first_byte_ns(), i, board.uart_baud),
              static_cast<uint8_t>(chunk.data()[i]));
        }
      }
    }
  } catch (const hil::transport::TransportError&) {
    return HAL_ERR_IO;
  }
}

[[noreturn]] void restart_firmware() {
  board.reset_pending = false;
  std::longjmp(restart_point, 1);
}

}  // namespace

extern "C" {

hal_status_t hal_wait_for_event(void) {
  if (!board.link) return HAL_ERR_IO;
  const hal_status_t status = next_event();
  if (board.reset_pending) restart_firmware();  // next_event's frame is gone: nothing is skipped
  return status;
}

hal_status_t hal_watchdog_start(uint32_t timeout_us) {
  if (timeout_us == 0) return HAL_ERR_ARG;
  board.watchdog_running = true;
  board.watchdog_timeout_ns = static_cast<int64_t>(timeout_us) * 1000;
  board.watchdog_deadline_ns = local_now_ns() + board.watchdog_timeout_ns;  // counted in the MCU's time
  return HAL_OK;
}

void hal_watchdog_kick(void) {
  if (board.watchdog_running) board.watchdog_deadline_ns = local_now_ns() + board.watchdog_timeout_ns;
}

hal_reset_cause_t hal_reset_cause(void) { return board.reset_cause; }

hal_status_t hal_reset(void) {
  if (!board.link) return HAL_ERR_UNSUPPORTED;
  begin_reset(static_cast<int64_t>(board.time_ns), HAL_RESET_SOFTWARE);
  restart_firmware();
}

void* hal_retained_ram(size_t* bytes) {
  if (bytes != nullptr) *bytes = board.retained.size();
  return board.retained.data();
}

size_t hal_nvm_size(void) { return board.nvm.size(); }

hal_status_t hal_nvm_read(uint32_t offset, uint8_t* buffer, size_t len) {
  if (buffer == nullptr || offset > board.nvm.size() || len > board.nvm.size() - offset) return HAL_ERR_ARG;
  std::copy_n(board.nvm.begin() + offset, len, buffer);
  return HAL_OK;
}

hal_status_t hal_nvm_write(uint32_t offset, const uint8_t* data, size_t len) {
  if (data == nullptr || offset > board.nvm.size() || len > board.nvm.size() - offset) return HAL_ERR_ARG;
  std::copy_n(data, len, board.nvm.begin() + offset);
  return store_nvm(offset, len) ? HAL_OK : HAL_ERR_IO;
}

size_t hal_uart_read(uint8_t* buffer, size_t capacity) {
  size_t n = 0;
  while (buffer != nullptr && n < capacity && !board.rx_fifo.empty()) {
    buffer[n++] = board.rx_fifo.front();
    board.rx_fifo.pop_front();
  }
  return n;
}

hal_status_t hal_battery_mv(uint16_t* millivolts) {
  if (millivolts == nullptr) return HAL_ERR_ARG;
  if (board.battery_mv == 0) return HAL_ERR_UNSUPPORTED;
  const uint32_t mv = board.battery_mv - board.faults_injected.battery_sag_mv();  // a sag is at most battery_mv
  *millivolts = static_cast<uint16_t>(std::min<uint32_t>(mv, 0xFFFF));
  return HAL_OK;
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
