#include "hil/firmware_host/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hil::firmware_host {

namespace {

using hil::v1::Fault;
using Int128 = __int128;
constexpr std::int64_t kPptPerUnit = 1'000'000'000'000;  // parts per 10^12 in 1
// 8N1: the stop bit's sample, 9.5 bit times after the start edge, must stay inside the 10-bit frame.
constexpr std::int64_t kUart8n1TolerancePpt = kPptPerUnit / 19;

Int128 floor_div(Int128 a, Int128 b) {  // b > 0
  Int128 q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}

bool is_single_event(Fault::Kind kind) {
  return kind == Fault::KIND_RAM_BIT_FLIP || kind == Fault::KIND_NVM_BIT_FLIP || kind == Fault::KIND_NVM_BYTE_WRITE ||
         kind == Fault::KIND_NVM_PAGE_ERASE;
}

bool is_firmware_kind(Fault::Kind kind) {
  return kind == Fault::KIND_BROWN_OUT || kind == Fault::KIND_BATTERY_SAG || kind == Fault::KIND_OSCILLATOR_DRIFT ||
         is_single_event(kind);
}

std::int64_t drift_ppt(const Fault& f) { return std::llround(f.value() * 1e6); }
std::int64_t sag_mv(const Fault& f) { return std::llround(f.value() * 1000.0); }

std::string seconds(std::int64_t t_ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g s", static_cast<double>(t_ns) * 1e-9);
  return text;
}

std::string hex_byte(int value) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%02X", value & 0xFF);
  return text;
}

}  // namespace

// ---- McuClock ----

std::int64_t McuClock::to_local(std::int64_t true_ns) const {
  if (offset_ppt_ == 0) return local_anchor_ns_ + (true_ns - true_anchor_ns_);
  const Int128 d = static_cast<Int128>(true_ns) - true_anchor_ns_;
  return local_anchor_ns_ + static_cast<std::int64_t>(d + floor_div(d * offset_ppt_, kPptPerUnit));
}

std::int64_t McuClock::to_true(std::int64_t local_ns) const {
  if (offset_ppt_ == 0) return true_anchor_ns_ + (local_ns - local_anchor_ns_);
  const Int128 l = static_cast<Int128>(local_ns) - local_anchor_ns_;
  Int128 d = floor_div(l * kPptPerUnit, kPptPerUnit + offset_ppt_);
  // to_local is monotonic: step to the first true time that reaches local_ns.
  while (to_local(true_anchor_ns_ + static_cast<std::int64_t>(d)) >= local_ns) --d;
  while (to_local(true_anchor_ns_ + static_cast<std::int64_t>(d)) < local_ns) ++d;
  return true_anchor_ns_ + static_cast<std::int64_t>(d);
}

void McuClock::set_offset(std::int64_t true_ns, std::int64_t offset_ppt) {
  local_anchor_ns_ = to_local(true_ns);
  true_anchor_ns_ = true_ns;
  offset_ppt_ = offset_ppt;
}

std::int64_t McuClock::true_period_ns(std::int64_t local_period_ns) const {
  if (offset_ppt_ == 0) return local_period_ns;
  const Int128 num = static_cast<Int128>(local_period_ns) * kPptPerUnit;
  const Int128 den = kPptPerUnit + offset_ppt_;
  return static_cast<std::int64_t>(floor_div(2 * num + den, 2 * den));
}

// ---- UART sampling ----

bool uart_offset_beyond_8n1_tolerance(std::int64_t offset_ppt) {
  return offset_ppt >= kUart8n1TolerancePpt || -offset_ppt >= kUart8n1TolerancePpt;
}

std::uint8_t uart_byte_as_received(std::uint8_t sent, std::int64_t offset_ppt) {
  // The frame as sent: start 0, data LSB first, stop 1; past it the line idles at 1.
  auto frame_bit = [sent](Int128 j) { return j <= 0 ? 0 : j <= 8 ? (sent >> (j - 1)) & 1 : 1; };
  std::uint8_t received = 0;
  for (int k = 1; k <= 8; ++k) {
    // Sample k at (k + 0.5) receiver bits = (k + 0.5)(1 + offset) sender bits after the start edge.
    const Int128 j = floor_div(static_cast<Int128>(2 * k + 1) * (kPptPerUnit + offset_ppt), 2 * kPptPerUnit);
    received = static_cast<std::uint8_t>(received | (frame_bit(j) << (k - 1)));
  }
  return received;
}

// ---- Windows and draws ----

DrawnBit draw_bit(std::uint64_t draw_seed, std::size_t bytes) {
  // splitmix64 (Steele, Lea, Flood 2014), the project's seed expander (virtual-device's rng.hpp).
  std::uint64_t state = draw_seed;
  auto next = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  DrawnBit drawn;
  // The offset by the multiply-shift reduction (bias below bytes / 2^64), the bit from the top 3 bits.
  drawn.offset = static_cast<std::int64_t>((static_cast<unsigned __int128>(next()) * bytes) >> 64);
  drawn.bit = static_cast<std::uint32_t>(next() >> 61);
  return drawn;
}

// ---- FaultInjector ----

void FaultInjector::load(const google::protobuf::RepeatedPtrField<Fault>& faults, Targets targets,
                         google::protobuf::RepeatedPtrField<hil::v1::FaultRejected>* rejected) {
  targets_ = std::move(targets);
  faults_.clear();
  ram_ = nullptr;
  const bool needs_ram = std::any_of(faults.begin(), faults.end(), [](const Fault& f) {
    return f.kind() == Fault::KIND_BROWN_OUT || f.kind() == Fault::KIND_RAM_BIT_FLIP;
  });
  if (needs_ram) {
    try {
      ram_ = &FirmwareRam::this_process();
    } catch (const std::exception& e) {
      ram_error_ = std::string("the firmware's RAM cannot be found: ") + e.what();
    }
  }
  for (const Fault& f : faults) {
    if (!is_firmware_kind(f.kind())) continue;
    Active a;
    a.fault = f;
    if (auto reason = prepare(a)) {
      auto* r = rejected->Add();
      r->set_id(f.id());
      r->set_reason(*reason);
      continue;
    }
    a.next_edge_ns = f.start_ns();
    faults_.push_back(std::move(a));
  }
  update_next_edge();
}

std::optional<std::string> FaultInjector::prepare(Active& a) {
  const Fault& f = a.fault;
  const std::string kind = Fault::Kind_Name(f.kind());
  if (f.start_ns() < 0) return "start_ns " + std::to_string(f.start_ns()) + " is before the run";
  if (!is_single_event(f.kind())) {
    if (f.target() != "mcu") return kind + " acts on target 'mcu', not '" + f.target() + "'";
    if (f.duration_ns() < 0 || f.period_ns() < 0) return "a negative duration_ns or period_ns";
    if (f.period_ns() > 0 && !(f.duty() > 0.0 && f.duty() <= 1.0)) return "duty must be in (0, 1] with a period";
    if (!std::isfinite(f.value())) return "value is not a number";
    if (f.kind() == Fault::KIND_BROWN_OUT && !ram_) return ram_error_;
    if (f.kind() == Fault::KIND_BATTERY_SAG && targets_.battery_mv == 0) {
      return "the battery is not measured in this run (FirmwareConfig.battery_mv is 0)";
    }
    if (f.kind() == Fault::KIND_OSCILLATOR_DRIFT && std::fabs(f.value()) >= 500000.0) {
      return "an oscillator offset of " + std::to_string(f.value()) + " ppm: beyond +-500000 ppm the MCU does not run";
    }
    return std::nullopt;
  }
  std::size_t bytes = 0;
  if (f.kind() == Fault::KIND_RAM_BIT_FLIP) {
    if (!ram_) return ram_error_;
    std::string error;
    a.ram_target = ram_->resolve(f.target(), &error);
    if (a.ram_target.empty()) return "target: " + error;  // "FIELD: " names the field in the harness's message
    bytes = target_bytes(a.ram_target);
  } else {
    if (f.target() != "nvm") return "target: " + kind + " acts on target 'nvm', not '" + f.target() + "'";
    bytes = targets_.nvm->size();
    if (f.kind() == Fault::KIND_NVM_PAGE_ERASE) return std::nullopt;
  }
  if (f.kind() == Fault::KIND_NVM_BYTE_WRITE && !(f.value() >= 0.0 && f.value() <= 255.0 && f.value() == std::floor(f.value()))) {
    return "value: " + std::to_string(f.value()) + " is not a byte (0 ... 255)";
  }
  if (f.kind() != Fault::KIND_NVM_BYTE_WRITE && f.bit() > 7) return "bit: " + std::to_string(f.bit()) + " is not a bit of a byte (0 ... 7)";
  if (f.offset() == -1) {
    const DrawnBit drawn = draw_bit(f.draw_seed(), bytes);
    a.offset = drawn.offset;
    // A bit given beside a drawn offset is kept: a campaign can draw the byte and choose the bit.
    a.bit = f.kind() == Fault::KIND_NVM_BYTE_WRITE ? 0 : f.has_bit() ? f.bit() : drawn.bit;
  } else if (f.offset() < 0 || static_cast<std::uint64_t>(f.offset()) >= bytes) {
    return "offset: " + std::to_string(f.offset()) + " is outside '" + f.target() + "' (" + std::to_string(bytes) + " bytes)";
  } else {
    a.offset = f.offset();
    a.bit = f.bit();
  }
  return std::nullopt;
}

void FaultInjector::update_next_edge() {
  next_edge_ns_ = kNeverNs;
  for (const auto& a : faults_) next_edge_ns_ = std::min(next_edge_ns_, a.next_edge_ns);
}

bool FaultInjector::supply_low() const {
  return std::any_of(faults_.begin(), faults_.end(), [](const Active& a) { return a.on && a.fault.kind() == Fault::KIND_BROWN_OUT; });
}

std::int64_t FaultInjector::clock_offset_ppt() const {
  std::int64_t ppt = 0;
  for (const auto& a : faults_) {
    if (a.on && a.fault.kind() == Fault::KIND_OSCILLATOR_DRIFT) ppt += drift_ppt(a.fault);
  }
  return ppt;
}

std::uint32_t FaultInjector::battery_sag_mv() const {
  std::int64_t mv = 0;
  for (const auto& a : faults_) {
    if (a.on && a.fault.kind() == Fault::KIND_BATTERY_SAG) mv += sag_mv(a.fault);
  }
  return static_cast<std::uint32_t>(std::clamp<std::int64_t>(mv, 0, targets_.battery_mv));
}

void FaultInjector::restore_power_on_ram() const {
  if (ram_) ram_->restore_power_on();
}

void FaultInjector::single_event(Active& a, std::int64_t t_ns, hil::v1::FaultApplied* c) {
  const Fault& f = a.fault;
  c->set_id(f.id());
  c->set_t_ns(t_ns);
  const std::string drawn = f.offset() == -1 ? " (drawn from seed " + std::to_string(f.draw_seed()) + ")" : "";
  if (f.kind() == Fault::KIND_RAM_BIT_FLIP) {
    const RamLocation at = locate(a.ram_target, static_cast<std::size_t>(a.offset));
    std::uint8_t* byte = at.object->address + at.offset;
    const int old_value = *byte;
    *byte = static_cast<std::uint8_t>(*byte ^ (1u << a.bit));
    c->set_location(at.object->name + "+" + std::to_string(at.offset) + " bit " + std::to_string(a.bit));
    c->set_what("bit " + std::to_string(a.bit) + " of byte " + std::to_string(a.offset) + " of " + f.target() + drawn +
                " flipped: " + hex_byte(old_value) + " -> " + hex_byte(*byte) + " (" + at.object->file + ", " +
                (at.object->in_bss ? ".bss" : ".data") + ")");
    c->set_old_value(old_value);
    c->set_new_value(*byte);
    return;
  }
  std::vector<std::uint8_t>& nvm = *targets_.nvm;
  std::string what;
  std::uint32_t first = static_cast<std::uint32_t>(a.offset);
  std::size_t count = 1;
  if (f.kind() == Fault::KIND_NVM_PAGE_ERASE) {
    const auto changed = std::count_if(nvm.begin(), nvm.end(), [](std::uint8_t b) { return b != 0xFF; });
    std::fill(nvm.begin(), nvm.end(), std::uint8_t{0xFF});
    first = 0;
    count = nvm.size();
    c->set_location("nvm page");
    what = "the NVM page erased to 0xFF (" + std::to_string(changed) + " of its " + std::to_string(nvm.size()) +
           " bytes were not 0xFF)";
  } else {
    const int old_value = nvm[first];
    if (f.kind() == Fault::KIND_NVM_BIT_FLIP) {
      nvm[first] = static_cast<std::uint8_t>(nvm[first] ^ (1u << a.bit));
      c->set_location("nvm+" + std::to_string(first) + " bit " + std::to_string(a.bit));
      what = "bit " + std::to_string(a.bit) + " of NVM byte " + std::to_string(first) + drawn + " flipped: ";
    } else {
      nvm[first] = static_cast<std::uint8_t>(f.value());
      c->set_location("nvm+" + std::to_string(first));
      what = "NVM byte " + std::to_string(first) + drawn + " written: ";
    }
    what += hex_byte(old_value) + " -> " + hex_byte(nvm[first]);
    c->set_old_value(old_value);
    c->set_new_value(nvm[first]);
  }
  const bool stored = !targets_.store_nvm || targets_.store_nvm(first, count);
  c->set_what(what + (stored ? "" : "; NOT written through to the NVM file (I/O error)"));
}

FaultEdgeEffects FaultInjector::apply_edges(std::int64_t t_ns,
                                            google::protobuf::RepeatedPtrField<hil::v1::FaultApplied>* applied,
                                            bool power_too) {
  const bool low_before = supply_low();
  const std::int64_t ppt_before = clock_offset_ppt();
  for (Active& a : faults_) {
    if (a.next_edge_ns != t_ns || (!power_too && a.fault.kind() == Fault::KIND_BROWN_OUT)) continue;
    const Fault& f = a.fault;
    if (is_single_event(f.kind())) {
      single_event(a, t_ns, applied->Add());
      a.next_edge_ns = kNeverNs;
      continue;
    }
    const bool was_on = a.on;
    a.on = hil::transport::fault_window_active(f, t_ns);
    a.next_edge_ns = hil::transport::next_fault_window_change_ns(f, t_ns);
    if (!a.on && a.next_edge_ns >= hil::transport::fault_window_end_ns(f)) a.next_edge_ns = kNeverNs;  // no activation left
    if (a.on && !was_on) {
      ++a.activations;
      if (a.confirmed) continue;
      a.confirmed = true;
      auto* c = applied->Add();
      c->set_id(f.id());
      c->set_t_ns(t_ns);
      const std::string until = f.duration_ns() > 0 ? "until " + seconds(hil::transport::fault_window_end_ns(f)) : "for the rest of the run";
      const std::string pattern =
          f.period_ns() > 0 ? " (intermittent: " + std::to_string(hil::transport::fault_on_ns_per_period(f)) + " ns of every " +
                                  std::to_string(f.period_ns()) + " ns)"
                            : "";
      if (f.kind() == Fault::KIND_BROWN_OUT) {
        c->set_location("mcu supply");
        c->set_what("supply below the brown-out threshold " + until + pattern +
                    ": the MCU stops, its transmit FIFO and RAM (retained RAM included) are lost, and it boots "
                    "with reset cause brown-out when the supply returns");
      } else if (f.kind() == Fault::KIND_BATTERY_SAG) {
        const std::int64_t sag = std::min<std::int64_t>(sag_mv(f), targets_.battery_mv);
        c->set_location("battery measurement");
        c->set_what("battery " + std::to_string(targets_.battery_mv) + " mV - " + std::to_string(sag_mv(f)) + " mV " + until + pattern);
        c->set_old_value(targets_.battery_mv);
        c->set_new_value(static_cast<std::int64_t>(targets_.battery_mv) - std::max<std::int64_t>(sag, 0));
      } else {
        const std::int64_t ppt = drift_ppt(f);
        char baud[64];
        std::snprintf(baud, sizeof baud, "%.2f", static_cast<double>(targets_.uart_baud) * (1.0 + static_cast<double>(ppt) / 1e12));
        char offset[32];
        std::snprintf(offset, sizeof offset, "%+g", f.value());
        c->set_location("mcu oscillator");
        c->set_what("MCU clock off by " + std::string(offset) + " ppm " + until + pattern +
                    ": its time, ADC timer and watchdog follow; UART " + std::to_string(targets_.uart_baud) +
                    " baud runs at " + baud + (uart_offset_beyond_8n1_tolerance(ppt)
                                                    ? ", beyond an 8N1 receiver's 1/19 tolerance: bytes garbled"
                                                    : ", within an 8N1 receiver's 1/19 tolerance: bytes intact"));
      }
    } else if (!a.on && was_on && a.next_edge_ns == kNeverNs) {
      auto* c = applied->Add();
      c->set_id(f.id());
      c->set_t_ns(t_ns);
      c->set_ended(true);
      c->set_activations(a.activations);
      c->set_location(f.kind() == Fault::KIND_BROWN_OUT      ? "mcu supply"
                      : f.kind() == Fault::KIND_BATTERY_SAG ? "battery measurement"
                                                            : "mcu oscillator");
      c->set_what(f.kind() == Fault::KIND_BROWN_OUT
                      ? "supply restored: the MCU boots with reset cause brown-out; " +
                            std::to_string(scans_lost_powered_off_) +
                            " ADC scans reached it while in reset and were lost (received bytes: uart_rx_overrun_bytes)"
                      : "back to nominal");
    }
  }
  update_next_edge();
  FaultEdgeEffects effects;
  const bool low_after = supply_low();
  effects.power_lost = !low_before && low_after;
  effects.power_restored = low_before && !low_after;
  effects.clock_changed = clock_offset_ppt() != ppt_before;
  return effects;
}

}  // namespace hil::firmware_host
