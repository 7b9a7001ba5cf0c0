#include "hil/device/sar_adc.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hil/device/rng.hpp"
#include "Vsar_adc.h"
#include "verilated.h"

namespace hil::device {

namespace {

constexpr int64_t kNsPerSecond = 1'000'000'000;
constexpr double kCodeSpan = 4096.0;  // 2^kCodeBits: LSB = Vref / 4096
constexpr uint64_t kJitterStream = 0x4A49'5454'0000'0000ULL;  // "JITT": aperture jitter draws

uint64_t whole_clock_hz(double clock_hz) {
  if (!(clock_hz >= 1.0 && clock_hz <= 1.0e9) || clock_hz != std::floor(clock_hz)) {
    throw std::invalid_argument("SarAdc: clock_hz must be a whole number of Hz in 1 .. 1e9, got " +
                                std::to_string(clock_hz));
  }
  return static_cast<uint64_t>(clock_hz);
}

}  // namespace

struct SarAdc::Impl {
  struct PendingTrigger {
    int64_t t_ns;
    int64_t edge_index;
  };

  Params params;
  int64_t clock_hz;  // whole Hz: edge times are exact integer arithmetic
  double lsb_v;      // Vref / 4096 (exact: power-of-two division)

  // Declared before the model so the model is destroyed first.
  std::unique_ptr<VerilatedContext> context;
  std::unique_ptr<Vsar_adc> model;

  int64_t next_edge_index = 0;  // first edge not clocked yet (edges before it are in the past)
  int64_t reached_t_ns = std::numeric_limits<int64_t>::min();
  uint64_t cycles_clocked = 0;

  // Triggers waiting for their edge; normally zero or one. Stored with a head index so popping
  // does not move memory; the vector is cleared (capacity kept) whenever it drains.
  std::vector<PendingTrigger> pending;
  size_t pending_head = 0;

  // State of the analog half and of the scan being assembled.
  bool rtl_busy = false;     // `busy` after the last clocked edge
  bool was_sampling = false; // `sample` after the last clocked edge
  double held_v = 0.0;
  Scan scan{};

  std::vector<double> thresholds_v;  // comparator threshold of each trial code
  std::vector<double> faulted_thresholds_v;  // the same with a comparator or reference fault
  const double* comparator_thresholds_v = nullptr;  // the thresholds in use: one of the two
  Faults faults{};
  hil::device::Rng jitter_rng;

  Impl(const Params& p, int64_t hz)
      : params(p), clock_hz(hz), lsb_v(p.reference_v / kCodeSpan),
        jitter_rng(hil::device::Rng::for_stream(p.jitter_seed, kJitterStream)) {
    thresholds_v.resize(kCodeSpan);
    for (size_t k = 0; k < thresholds_v.size(); ++k) {
      thresholds_v[k] = p.threshold_v.empty() ? static_cast<double>(k) * lsb_v : p.threshold_v[k];
    }
    comparator_thresholds_v = thresholds_v.data();
  }

  int64_t edge_time_ns(int64_t k) const {
    // floor(k * 1e9 / f) without overflow: split k into whole seconds and remainder cycles.
    const int64_t whole_s = k / clock_hz;
    const int64_t rest = k % clock_hz;
    return whole_s * kNsPerSecond + (rest * kNsPerSecond) / clock_hz;
  }

  int64_t first_edge_at_or_after(int64_t t_ns) const {
    if (t_ns <= 0) return 0;
    // Smallest k with k * 1e9 / f >= t, i.e. ceil(t * f / 1e9), split to avoid overflow.
    const int64_t whole_s = t_ns / kNsPerSecond;
    const int64_t rest_ns = t_ns % kNsPerSecond;
    return whole_s * clock_hz + (rest_ns * clock_hz + kNsPerSecond - 1) / kNsPerSecond;
  }

  // Largest edge index whose time is <= t_ns (-1 if none).
  int64_t last_edge_at_or_before(int64_t t_ns) const {
    if (t_ns < 0) return -1;
    const int64_t k = first_edge_at_or_after(t_ns);
    return edge_time_ns(k) > t_ns ? k - 1 : k;
  }

  bool has_pending() const { return pending_head < pending.size(); }

  void report(int64_t t_ns) const {
    const Vsar_adc& m = *model;
    params.observer->evaluated({t_ns, m.clk != 0, m.rst_n != 0, m.trigger != 0, m.comparator != 0, m.last_channel,
                                held_v, m.trial, m.fault_stuck0_mask, m.fault_stuck1_mask, m.fault_no_eoc != 0});
  }

  void reset() {
    Vsar_adc& m = *model;
    m.clk = 0;
    m.trigger = 0;
    m.comparator = 0;
    m.last_channel = static_cast<uint8_t>(params.channels - 1);
    m.fault_stuck0_mask = 0;
    m.fault_stuck1_mask = 0;
    m.fault_no_eoc = 0;
    // Drive a real falling edge on rst_n: the reset is edge-sensitive.
    for (const uint8_t rst_n : {1, 0, 1}) {
      m.rst_n = rst_n;
      m.eval();
      if (params.observer) report(0);
    }
    rtl_busy = m.busy;
    was_sampling = m.sample;
  }

  // One rising edge plus the analog hook. Inputs for this edge (trigger, comparator) are set
  // before it; the hook reads the registered outputs and prepares the comparator for the next.
  void clock_edge(int64_t k, bool trigger_now, int64_t trigger_t_ns, const InputFn& input,
                  std::vector<Scan>& completed) {
    Vsar_adc& m = *model;
    m.trigger = trigger_now;
    m.clk = 1;
    m.eval();
    ++cycles_clocked;

    const bool now_busy = m.busy;
    if (!rtl_busy && now_busy) {  // the trigger started a scan
      scan = Scan{};
      scan.trigger_t_ns = trigger_t_ns;
    }
    rtl_busy = now_busy;

    const bool sampling = m.sample;
    if (was_sampling && !sampling) {
      // The sample-and-hold opens at this edge: the held value is the input now, constant for
      // the bit cycles that follow.
      int64_t t_ns = edge_time_ns(k) + params.aperture_delay_ns;
      if (params.aperture_jitter_rms_ns > 0) {
        t_ns += static_cast<int64_t>(std::llround(params.aperture_jitter_rms_ns * jitter_rng.normal()));
      }
      const unsigned mux_input = m.mux_sel;
      held_v = input(mux_input, t_ns);
      scan.sample_t_ns[mux_input] = t_ns;
    }
    was_sampling = sampling;
    // After the hold: the traced voltage steps at the hold edge.
    if (params.observer) report(edge_time_ns(k));

    if (m.result_valid) scan.codes[m.result_channel] = m.result_code;
    if (m.scan_done) {
      scan.done_t_ns = edge_time_ns(k);
      scan.overrun = m.overrun;
      completed.push_back(scan);
    }

    // Comparator: held voltage against the reference DAC at the current trial code.
    m.comparator = held_v >= comparator_thresholds_v[m.trial];
    m.trigger = 0;
    m.clk = 0;
    m.eval();
    if (params.observer) report(edge_time_ns(k) + (edge_time_ns(k + 1) - edge_time_ns(k)) / 2);
  }
};

SarAdc::SarAdc(const Params& params) {
  const uint64_t hz = whole_clock_hz(params.clock_hz);
  if (!(params.reference_v > 0.0) || !std::isfinite(params.reference_v)) {
    throw std::invalid_argument("SarAdc: reference_v must be positive and finite");
  }
  if (!params.threshold_v.empty() && params.threshold_v.size() != static_cast<size_t>(kCodeSpan)) {
    throw std::invalid_argument("SarAdc: threshold_v must hold 4096 thresholds, got " + std::to_string(params.threshold_v.size()));
  }
  if (params.aperture_delay_ns < 0 || !(params.aperture_jitter_rms_ns >= 0)) {
    throw std::invalid_argument("SarAdc: aperture delay and jitter must be >= 0");
  }
  if (params.channels < 1 || params.channels > kMuxInputs) {
    throw std::invalid_argument("SarAdc: channels must be 1..7, got " +
                                std::to_string(params.channels));
  }
  impl_ = std::make_unique<Impl>(params, static_cast<int64_t>(hz));
  impl_->context = std::make_unique<VerilatedContext>();
  // The model is Verilated single-threaded; a context left at its default (one thread per core) starts
  // an idle worker thread per model, which a forked device (docs/protocol.md) would then wait on forever.
  impl_->context->threads(1);
  impl_->model = std::make_unique<Vsar_adc>(impl_->context.get(), "sar_adc");
  impl_->pending.reserve(4);
  impl_->reset();
}

SarAdc::~SarAdc() {
  if (impl_ && impl_->model) impl_->model->final();
}

void SarAdc::run_until(int64_t t_ns, const InputFn& input, std::vector<Scan>& completed) {
  Impl& s = *impl_;
  if (t_ns < s.reached_t_ns) return;
  s.reached_t_ns = t_ns;
  const int64_t last_edge = s.last_edge_at_or_before(t_ns);

  for (;;) {
    int64_t k = s.next_edge_index;
    bool trigger_now = false;
    int64_t trigger_t_ns = 0;
    if (s.has_pending()) {
      const Impl::PendingTrigger& next = s.pending[s.pending_head];
      if (!s.rtl_busy) k = next.edge_index;  // idle: jump straight to the trigger edge
      if (next.edge_index == k) {
        trigger_now = true;
        trigger_t_ns = next.t_ns;
      }
    } else if (!s.rtl_busy) {
      break;  // idle and nothing due: the RTL would not change, so skip the cycles
    }
    if (k > last_edge) break;

    if (trigger_now && ++s.pending_head == s.pending.size()) {
      s.pending.clear();
      s.pending_head = 0;
    }
    s.clock_edge(k, trigger_now, trigger_t_ns, input, completed);
    s.next_edge_index = k + 1;
  }
}

void SarAdc::trigger(int64_t t_ns) {
  Impl& s = *impl_;
  // An edge that was already clocked cannot be revisited: use the first one still ahead.
  int64_t edge = std::max(s.first_edge_at_or_after(t_ns), s.next_edge_index);
  if (s.has_pending()) {
    const int64_t last_pending = s.pending.back().edge_index;
    if (edge <= last_pending) return;  // same edge: one pulse
  }
  s.pending.push_back({t_ns, edge});
}

void SarAdc::set_faults(const Faults& faults) {
  Impl& s = *impl_;
  if (faults.stuck0_mask > kMaxCode || faults.stuck1_mask > kMaxCode) {
    throw std::invalid_argument("SarAdc: fault masks must fit the 12-bit SAR register");
  }
  if (!std::isfinite(faults.comparator_offset_v) || !std::isfinite(faults.reference_drop_v) ||
      !(faults.reference_drop_v < s.params.reference_v)) {
    throw std::invalid_argument("SarAdc: comparator offset and reference drop must be finite, the drop below reference_v");
  }
  if (faults.comparator_offset_v != 0 || faults.reference_drop_v != 0) {
    // The reference DAC's levels (with their gain and INL errors) scale with its reference; the
    // comparator's own offset does not, and a comparator fault adds to it.
    const double scale = (s.params.reference_v - faults.reference_drop_v) / s.params.reference_v;
    const double offset_v = s.params.threshold_offset_v;
    s.faulted_thresholds_v.resize(s.thresholds_v.size());
    for (size_t k = 0; k < s.thresholds_v.size(); ++k) {
      s.faulted_thresholds_v[k] = offset_v + (s.thresholds_v[k] - offset_v) * scale + faults.comparator_offset_v;
    }
    s.comparator_thresholds_v = s.faulted_thresholds_v.data();
  } else {
    s.comparator_thresholds_v = s.thresholds_v.data();
  }
  s.faults = faults;
  Vsar_adc& m = *s.model;
  m.fault_stuck0_mask = faults.stuck0_mask;
  m.fault_stuck1_mask = faults.stuck1_mask;
  m.fault_no_eoc = faults.no_end_of_conversion;
  m.eval();  // the masks reach `trial` combinationally; the comparator answers the new trial
  m.comparator = s.held_v >= s.comparator_thresholds_v[m.trial];
  m.eval();
}

const SarAdc::Faults& SarAdc::faults() const { return impl_->faults; }

uint16_t SarAdc::last_result_code() const { return impl_->model->result_code; }

bool SarAdc::busy() const { return impl_->rtl_busy || impl_->has_pending(); }

uint64_t SarAdc::clock_cycles() const { return impl_->cycles_clocked; }

int64_t SarAdc::scan_duration_ns() const {
  return impl_->edge_time_ns(static_cast<int64_t>(impl_->params.channels) * kCyclesPerChannel);
}

int64_t SarAdc::clock_period_ns() const { return impl_->edge_time_ns(1); }

const SarAdc::Params& SarAdc::params() const { return impl_->params; }

int64_t SarAdc::edge_time_ns(int64_t edge_index) const { return impl_->edge_time_ns(edge_index); }

int64_t SarAdc::first_edge_at_or_after(int64_t t_ns) const {
  return impl_->first_edge_at_or_after(t_ns);
}

int64_t SarAdc::ideal_code(double v, double reference_v) {
  if (std::isnan(v)) return 0;
  const double lsb_v = reference_v / kCodeSpan;
  if (v < lsb_v) return 0;
  if (v >= static_cast<double>(kMaxCode) * lsb_v) return kMaxCode;
  auto code = static_cast<int64_t>(std::floor(v / lsb_v));
  // Settle on the comparator's own thresholds (code k <=> v >= k * lsb) against rounding.
  while (code < kMaxCode && v >= static_cast<double>(code + 1) * lsb_v) ++code;
  while (code > 0 && v < static_cast<double>(code) * lsb_v) --code;
  return code;
}

}  // namespace hil::device
