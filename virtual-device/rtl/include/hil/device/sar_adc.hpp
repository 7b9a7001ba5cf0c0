// The device's 12-bit SAR ADC: the Verilated scan controller / SAR register (sar_adc.sv) clocked
// on virtual time, with the analog half (mux input voltage, sample-and-hold, comparator,
// reference DAC) modelled here in C++ and evaluated once per clock. See docs/adc.md.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace hil::device {

class SarAdc {
 public:
  // Cycle counts fixed by the RTL (sar_adc.sv, ACQUIRE_CYCLES = 2, 12 bits).
  static constexpr unsigned kMuxInputs = 7;
  static constexpr unsigned kCodeBits = 12;
  static constexpr unsigned kAcquireCycles = 2;
  static constexpr unsigned kCyclesPerChannel = kAcquireCycles + kCodeBits;  // 14
  static constexpr uint16_t kMaxCode = (1u << kCodeBits) - 1;                // 4095

  // The RTL's inputs at one evaluation of the model, reported to an Observer (the traced copy of the
  // model that writes waveforms, adc_waveform.hpp, is driven from these).
  struct Evaluation {
    int64_t t_ns = 0;         // a rising edge at its time; the falling half of a clock half a period later
    bool clk = false;
    bool rst_n = true;
    bool trigger = false;
    bool comparator = false;
    uint8_t last_channel = 0;
    double held_v = 0.0;      // the sample-and-hold's output, volts
    uint16_t trial = 0;       // the model's trial code after this evaluation (a copy must agree)
    uint16_t fault_stuck0_mask = 0;  // the fault port's inputs at this evaluation
    uint16_t fault_stuck1_mask = 0;
    bool fault_no_eoc = false;
  };
  class Observer {
   public:
    virtual ~Observer() = default;
    // Called after each evaluation of the model, in order, from the constructor's reset on.
    virtual void evaluated(const Evaluation& evaluation) = 0;
  };

  struct Params {
    double clock_hz = 1.0e6;   // ADC clock; a whole number of Hz, 1 Hz .. 1 GHz
    double reference_v = 5.0;  // Vref
    unsigned channels = 7;     // mux inputs converted per scan, 1..7 (the RTL supports 7)
    // Non-idealities of the analog half (docs/adc.md). Empty: the ideal thresholds k * Vref / 4096.
    // Otherwise 4096 values: the comparator's threshold for each trial code (offset, gain, reference
    // error, INL and DNL folded in).
    std::vector<double> threshold_v;
    double threshold_offset_v = 0;       // the comparator's own offset folded into threshold_v (it does
                                         // not scale with the reference; the rest of each threshold does)
    int64_t aperture_delay_ns = 0;       // the sample-and-hold opens this long after its clock edge
    double aperture_jitter_rms_ns = 0;   // plus a Gaussian jitter of this RMS
    uint64_t jitter_seed = 0;            // seed of the jitter draws
    // Told of every evaluation of the model when set (it must outlive the SarAdc); without one the
    // clock loop only tests this pointer.
    Observer* observer = nullptr;
  };

  // Analog value at mux input `mux_input` at virtual time t_ns (called at the sample-and-hold
  // instant, once per converted channel).
  using InputFn = std::function<double(unsigned mux_input, int64_t t_ns)>;

  struct Scan {
    int64_t trigger_t_ns = 0;               // time passed to trigger()
    int64_t done_t_ns = 0;                  // time of the end-of-sequence pulse
    std::array<uint16_t, 7> codes{};        // by mux input; 0 for inputs not converted
    std::array<int64_t, 7> sample_t_ns{};   // sample-and-hold instant of each channel
    bool overrun = false;                   // a trigger was ignored while this scan converted
  };

  // Faults of the converter (docs/fault-injection.md, "Device"): the RTL's fault port (stuck SAR register
  // bits, a conversion that never ends) and the analog half's comparator and reference. All zero: none.
  struct Faults {
    uint16_t stuck0_mask = 0;           // SAR register bits stuck at 0
    uint16_t stuck1_mask = 0;           // SAR register bits stuck at 1
    bool no_end_of_conversion = false;  // the conversion under way does not end while set
    double comparator_offset_v = 0;     // the comparator trips at its threshold + this
    double reference_drop_v = 0;        // the reference DAC's reference is reference_v − this
    bool operator==(const Faults&) const = default;
  };

  // Throws std::invalid_argument for parameters outside the ranges above.
  explicit SarAdc(const Params& params);
  ~SarAdc();
  SarAdc(const SarAdc&) = delete;
  SarAdc& operator=(const SarAdc&) = delete;

  // Clocks the RTL up to (and including edges at) t_ns, skipping idle cycles (when not busy and
  // no trigger is due, time jumps without clocking). Completed scans are appended to
  // `completed`. A t_ns earlier than a previous call does nothing.
  void run_until(int64_t t_ns, const InputFn& input, std::vector<Scan>& completed);

  // Raises the timer trigger at t_ns (the caller has called run_until(t_ns) first). It is seen at
  // the first rising edge at or after t_ns that has not been clocked yet. If a scan is still
  // converting there, the RTL ignores it and flags overrun on the scan being converted.
  void trigger(int64_t t_ns);

  // Drives `faults` from the next clocked edge on (between run_until calls). Throws std::invalid_argument
  // for masks beyond 12 bits, a non-finite value or a drop that leaves no positive reference.
  void set_faults(const Faults& faults);
  const Faults& faults() const;
  // The RTL's result register: the code of the last channel converted (0 before any).
  uint16_t last_result_code() const;

  // True while a scan converts, or when a trigger is waiting for its edge (the scan will start).
  bool busy() const;
  uint64_t clock_cycles() const;      // cycles actually clocked (idle ones skipped)
  int64_t scan_duration_ns() const;   // trigger edge to scan_done edge
  int64_t clock_period_ns() const;    // nominal period, 1e9 / clock_hz rounded down
  const Params& params() const;

  // Time of rising edge k: floor(k * 1e9 / clock_hz) ns.
  int64_t edge_time_ns(int64_t edge_index) const;
  // Index of the first rising edge at or after t_ns.
  int64_t first_edge_at_or_after(int64_t t_ns) const;

  // floor(v / Vref * 4096) clipped to 0..4095, with the thresholds computed exactly as the
  // comparator model does (code k <=> v >= k * Vref / 4096); NaN gives 0.
  static int64_t ideal_code(double v, double reference_v);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hil::device
