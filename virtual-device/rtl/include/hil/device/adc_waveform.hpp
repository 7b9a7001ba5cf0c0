// Waveforms of the SAR ADC and the analog chains in one FST file (`hil run --trace`, docs/waveforms.md).
//
// An AdcWaveform is the SarAdc's Observer: it drives a traced copy of the RTL (sar_adc_waveform.sv,
// Verilated with Verilator's FST writer into its own library) with the inputs the untraced model saw,
// and sets the copy's real-valued ports to the analog voltages the device node computed. The untraced
// model still produces every code; the copy only draws, and it is checked against the model at every
// evaluation. Evaluations and analog points at the same virtual time are dumped together, once.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hil/device/sar_adc.hpp"

namespace hil::device {

// One signal of the waveform file: its name in the FST (scope sar_adc_waveform), width, unit, meaning.
struct WaveformSignal {
  std::string name;
  unsigned bits;  // 0: a real (64-bit float) signal
  std::string unit;
  std::string meaning;
};

// Every signal the file holds, in declaration order (docs/waveforms.md is this table).
const std::vector<WaveformSignal>& waveform_signals();

class AdcWaveform : public SarAdc::Observer {
 public:
  // The voltages of one analog chain at one point of the analog grid, volts.
  struct ChainNodes {
    double sensor_v = 0.0;     // sensor output (with its noise)
    double amplifier_v = 0.0;  // gain-stage output (after the rails)
    double filter_v = 0.0;     // low-pass output: the ADC's mux input
  };

  // Opens `fst_file` (throws std::runtime_error naming it when it cannot) for the virtual-time window
  // [t_begin_ns, t_end_ns]; nothing outside the window is dumped.
  AdcWaveform(const std::filesystem::path& fst_file, int64_t t_begin_ns, int64_t t_end_ns);
  ~AdcWaveform() override;
  AdcWaveform(const AdcWaveform&) = delete;
  AdcWaveform& operator=(const AdcWaveform&) = delete;

  // Drives the traced copy; throws std::logic_error if the copy's trial code differs from the model's.
  void evaluated(const SarAdc::Evaluation& evaluation) override;

  // Queues chain `mux_input`'s voltages at analog grid time t_ns (the ports change there, in time order
  // with the ADC's evaluations). Points of one time may come chain by chain.
  void analog_point(unsigned mux_input, int64_t t_ns, const ChainNodes& nodes);
  // Applies the queued analog points up to and including t_ns (the end of a quantum).
  void advance_to(int64_t t_ns);

  // Applies what is queued, dumps the last time and closes the file; throws std::runtime_error if the
  // file is not there afterwards. Later calls do nothing.
  void close();

  uint64_t dumps() const { return dumps_; }  // time steps written

 private:
  struct AnalogPoint {
    int64_t t_ns;
    std::array<ChainNodes, SarAdc::kMuxInputs> chains;
  };
  struct Model;

  void apply(const AnalogPoint& point);
  void apply_analog_before(int64_t t_ns, bool including);
  // The copy's state is final for time `t_ns` once a later time arrives: dump the pending time then.
  void at_time(int64_t t_ns);

  std::filesystem::path file_;
  int64_t t_begin_ns_, t_end_ns_;
  std::unique_ptr<Model> model_;
  std::deque<AnalogPoint> analog_;  // queued, in time order
  std::array<ChainNodes, SarAdc::kMuxInputs> last_nodes_{};
  int64_t pending_t_ns_ = -1;       // time of the evaluations not dumped yet (-1: none)
  uint64_t dumps_ = 0;
  bool closed_ = false;
};

}  // namespace hil::device
