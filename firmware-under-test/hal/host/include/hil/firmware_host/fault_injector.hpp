// The faults the firmware node's host HAL applies (docs/fault-injection.md, "Power, clock and memory"):
// brown-out, battery sag, oscillator drift, RAM bit flips and the NVM kinds of hil.v1.Fault. The HAL
// asks for the next edge of any fault's time window, processes it at its exact virtual time, and reads
// the state the faults leave (supply low, clock offset, battery sag) where its peripherals need it.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hil/firmware_host/firmware_ram.hpp"
#include "hil/transport/fault_window.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::firmware_host {

using hil::transport::kNeverNs;  // the window is hil/transport/fault_window.hpp's, as on the device

// The MCU's clock against true virtual time: piecewise linear, off by offset_ppt (parts per 10^12)
// since its last anchor, and continuous in its own (local) time across a change of rate.
class McuClock {
 public:
  // The MCU's own time at true time t (floor).
  std::int64_t to_local(std::int64_t true_ns) const;
  // The first true time at which the MCU's time reaches local_ns.
  std::int64_t to_true(std::int64_t local_ns) const;
  // From true time t on, the clock runs off by offset_ppt.
  void set_offset(std::int64_t true_ns, std::int64_t offset_ppt);
  std::int64_t offset_ppt() const { return offset_ppt_; }
  // A period the MCU counts in its own time, in true ns (rounded to the nearest ns).
  std::int64_t true_period_ns(std::int64_t local_period_ns) const;

 private:
  std::int64_t true_anchor_ns_ = 0;
  std::int64_t local_anchor_ns_ = 0;
  std::int64_t offset_ppt_ = 0;
};

// A UART byte as an 8N1 receiver clocked at the nominal rate samples it when the sender's clock is off
// by offset_ppt: each bit is sampled at its nominal middle; the stop-bit sample stays within the frame
// below 1/19 (5.26 %) and the data bits below 1/17 (5.88 %). Bits sampled past the frame read idle (1).
std::uint8_t uart_byte_as_received(std::uint8_t sent, std::int64_t offset_ppt);
// Whether uart_byte_as_received can differ from the byte sent at this offset (|offset| ≥ 1/19).
bool uart_offset_beyond_8n1_tolerance(std::int64_t offset_ppt);

// What an edge changed that the HAL must act on.
struct FaultEdgeEffects {
  bool power_lost = false;      // the supply fell below the brown-out threshold: the MCU stops
  bool power_restored = false;  // it came back: the MCU boots with reset cause brown-out
  bool clock_changed = false;   // the oscillator's offset changed: re-time the timer and the watchdog
};

class FaultInjector {
 public:
  // What the faults act on, owned by the HAL.
  struct Targets {
    std::vector<std::uint8_t>* nvm = nullptr;                  // the NVM page
    std::function<bool(std::uint32_t, std::size_t)> store_nvm;  // writes bytes of it through to its file
    std::uint32_t battery_mv = 0;                              // 0: not modelled
    std::uint32_t uart_baud = 0;
  };

  // Takes Configure's faults: keeps the firmware node's kinds (others are not its business) and
  // answers those it cannot apply in *rejected.
  void load(const google::protobuf::RepeatedPtrField<hil::v1::Fault>& faults, Targets targets,
            google::protobuf::RepeatedPtrField<hil::v1::FaultRejected>* rejected);
  bool empty() const { return faults_.empty(); }

  // The earliest virtual time at which a fault's state changes; kNeverNs when none will.
  std::int64_t next_edge_ns() const { return next_edge_ns_; }
  // Applies every edge due at t_ns (next_edge_ns()), confirming in *applied what took effect or ended;
  // with power_too false, a brown-out's edges are left for later (before the firmware's first boot).
  FaultEdgeEffects apply_edges(std::int64_t t_ns, google::protobuf::RepeatedPtrField<hil::v1::FaultApplied>* applied,
                               bool power_too = true);

  bool supply_low() const;
  std::int64_t clock_offset_ppt() const;
  std::uint32_t battery_sag_mv() const;
  // The firmware's .data and .bss back to their power-on contents (a brown-out's power-up).
  void restore_power_on_ram() const;
  // A scan that reached the MCU while a brown-out held it in reset (reported when the brown-out ends).
  void count_scan_lost_powered_off() { ++scans_lost_powered_off_; }

 private:
  struct Active {
    hil::v1::Fault fault;
    std::int64_t next_edge_ns = kNeverNs;
    bool on = false;
    bool confirmed = false;
    std::uint32_t activations = 0;
    std::vector<const FirmwareObject*> ram_target;  // ram_bit_flip
    std::int64_t offset = 0;                        // memory kinds: the byte, drawn if asked
    std::uint32_t bit = 0;
  };
  std::optional<std::string> prepare(Active& a);
  void single_event(Active& a, std::int64_t t_ns, hil::v1::FaultApplied* confirmation);
  void update_next_edge();

  Targets targets_;
  const FirmwareRam* ram_ = nullptr;  // read when a fault needs it
  std::string ram_error_;
  std::vector<Active> faults_;
  std::int64_t next_edge_ns_ = kNeverNs;
  std::uint64_t scans_lost_powered_off_ = 0;
};

// The fault's own draw of a byte offset in [0, bytes) and a bit in [0, 8): splitmix64 from draw_seed.
struct DrawnBit {
  std::int64_t offset = 0;
  std::uint32_t bit = 0;
};
DrawnBit draw_bit(std::uint64_t draw_seed, std::size_t bytes);

}  // namespace hil::firmware_host
