#include "hil/device/adc_waveform.hpp"

#include <algorithm>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "Vsar_adc_waveform.h"
#include "verilated.h"
#include "verilated_fst_c.h"

namespace hil::device {

const std::vector<WaveformSignal>& waveform_signals() {
  static const std::vector<WaveformSignal> signals = [] {
    std::vector<WaveformSignal> s = {
        {"clk", 1, "", "ADC clock; rising edges at floor(k * 1e9 / clock_hz) ns, falling half a period later"},
        {"rst_n", 1, "", "asynchronous reset, active low (pulsed at t = 0)"},
        {"trigger", 1, "", "one-cycle scan start from the timer"},
        {"last_channel", 3, "", "last mux input of a scan"},
        {"comparator", 1, "", "1 = held_v >= threshold of trial; set after each rising edge, registered at the next"},
        {"fault_stuck0_mask", 12, "", "fault port: SAR register bits stuck at 0 (0 without an ADC fault)"},
        {"fault_stuck1_mask", 12, "", "fault port: SAR register bits stuck at 1 (0 without an ADC fault)"},
        {"fault_no_eoc", 1, "", "fault port: 1 while a conversion is held from signalling its end"},
        {"mux_sel", 3, "", "mux input being sampled or converted"},
        {"sample", 1, "", "sample-and-hold tracking; the hold instant is the rising edge at which it falls"},
        {"trial", 12, "code", "code on the reference DAC: sar_register | bit_under_test"},
        {"busy", 1, "", "a scan is converting"},
        {"result_valid", 1, "", "end of conversion: result_channel / result_code valid for one cycle"},
        {"result_channel", 3, "", "mux input of the finished conversion"},
        {"result_code", 12, "code", "the conversion's 12-bit code"},
        {"scan_done", 1, "", "end of the scan (all channels converted)"},
        {"overrun", 1, "", "a trigger was ignored while this scan converted"},
        {"held_v", 0, "V", "sample-and-hold output: the voltage being converted"},
    };
    for (unsigned m = 0; m < SarAdc::kMuxInputs; ++m) {
      const std::string mux = "mux" + std::to_string(m);
      s.push_back({mux + "_sensor_v", 0, "V", "sensor output of the chain on mux input " + std::to_string(m)});
      s.push_back({mux + "_amplifier_v", 0, "V", "gain-stage output of that chain"});
      s.push_back({mux + "_filter_v", 0, "V", "low-pass output of that chain: the ADC's mux input"});
    }
    s.push_back({"sar_register", 12, "code", "the SAR register: the bits decided so far in this conversion"});
    s.push_back({"bit_under_test", 12, "code", "one-hot: the bit the comparator is deciding (0 outside a conversion)"});
    return s;
  }();
  return signals;
}

struct AdcWaveform::Model {
  // Declared in construction order; destroyed in reverse: the file closes before the model goes.
  std::unique_ptr<VerilatedContext> context;
  std::unique_ptr<Vsar_adc_waveform> top;
  std::unique_ptr<VerilatedFstC> fst;
  std::array<std::array<double*, 3>, SarAdc::kMuxInputs> ports{};  // [mux][sensor, amplifier, filter]
};

AdcWaveform::AdcWaveform(const std::filesystem::path& fst_file, int64_t t_begin_ns, int64_t t_end_ns)
    : file_(fst_file), t_begin_ns_(t_begin_ns), t_end_ns_(t_end_ns), model_(std::make_unique<Model>()) {
  if (t_begin_ns < 0 || t_end_ns <= t_begin_ns) {
    throw std::invalid_argument("waveform: the window must satisfy 0 <= t_begin_ns < t_end_ns");
  }
  Model& m = *model_;
  m.context = std::make_unique<VerilatedContext>();
  m.context->threads(1);  // single-threaded model: no idle worker thread (sar_adc.cpp)
  m.context->traceEverOn(true);
  m.top = std::make_unique<Vsar_adc_waveform>(m.context.get(), "TOP");
  Vsar_adc_waveform& t = *m.top;
  m.ports = {{{&t.mux0_sensor_v, &t.mux0_amplifier_v, &t.mux0_filter_v},
              {&t.mux1_sensor_v, &t.mux1_amplifier_v, &t.mux1_filter_v},
              {&t.mux2_sensor_v, &t.mux2_amplifier_v, &t.mux2_filter_v},
              {&t.mux3_sensor_v, &t.mux3_amplifier_v, &t.mux3_filter_v},
              {&t.mux4_sensor_v, &t.mux4_amplifier_v, &t.mux4_filter_v},
              {&t.mux5_sensor_v, &t.mux5_amplifier_v, &t.mux5_filter_v},
              {&t.mux6_sensor_v, &t.mux6_amplifier_v, &t.mux6_filter_v}}};
  m.fst = std::make_unique<VerilatedFstC>();
  t.trace(m.fst.get(), 99);
  m.fst->set_time_unit("1ns");
  m.fst->set_time_resolution("1ns");
  m.fst->open(fst_file.c_str());
  if (!m.fst->isOpen()) throw std::runtime_error("waveform: cannot open " + fst_file.string() + " for writing");
}

AdcWaveform::~AdcWaveform() {
  if (model_ && model_->fst && model_->fst->isOpen()) model_->fst->close();
  if (model_ && model_->top) model_->top->final();
}

void AdcWaveform::at_time(int64_t t_ns) {
  if (pending_t_ns_ >= 0 && t_ns > pending_t_ns_) {
    if (pending_t_ns_ >= t_begin_ns_ && pending_t_ns_ <= t_end_ns_) {
      model_->fst->dump(static_cast<uint64_t>(pending_t_ns_));
      ++dumps_;
    }
  }
  // A time earlier than one already pending (an analog grid finer than half an ADC clock) is drawn at the
  // pending time: FST times only go forward.
  pending_t_ns_ = std::max(pending_t_ns_, t_ns);
}

void AdcWaveform::apply(const AnalogPoint& point) {
  at_time(point.t_ns);
  for (unsigned mux = 0; mux < SarAdc::kMuxInputs; ++mux) {
    *model_->ports[mux][0] = point.chains[mux].sensor_v;
    *model_->ports[mux][1] = point.chains[mux].amplifier_v;
    *model_->ports[mux][2] = point.chains[mux].filter_v;
  }
  last_nodes_ = point.chains;
  model_->top->eval();
}

void AdcWaveform::apply_analog_before(int64_t t_ns, bool including) {
  while (!analog_.empty() && (analog_.front().t_ns < t_ns || (including && analog_.front().t_ns == t_ns))) {
    apply(analog_.front());
    analog_.pop_front();
  }
}

void AdcWaveform::evaluated(const SarAdc::Evaluation& e) {
  if (closed_ || e.t_ns > t_end_ns_) return;  // nothing after the window is drawn
  apply_analog_before(e.t_ns, true);
  at_time(e.t_ns);
  Vsar_adc_waveform& t = *model_->top;
  t.clk = e.clk;
  t.rst_n = e.rst_n;
  t.trigger = e.trigger;
  t.comparator = e.comparator;
  t.last_channel = e.last_channel;
  t.held_v = e.held_v;
  t.fault_stuck0_mask = e.fault_stuck0_mask;
  t.fault_stuck1_mask = e.fault_stuck1_mask;
  t.fault_no_eoc = e.fault_no_eoc;
  t.eval();
  if (t.trial != e.trial) {
    throw std::logic_error("waveform: the traced ADC model's trial code " + std::to_string(t.trial) +
                           " differs from the model's " + std::to_string(e.trial) + " at t = " +
                           std::to_string(e.t_ns) + " ns");
  }
}

void AdcWaveform::analog_point(unsigned mux_input, int64_t t_ns, const ChainNodes& nodes) {
  if (closed_ || t_ns > t_end_ns_ || mux_input >= SarAdc::kMuxInputs) return;
  auto at = std::lower_bound(analog_.begin(), analog_.end(), t_ns,
                             [](const AnalogPoint& p, int64_t t) { return p.t_ns < t; });
  if (at == analog_.end() || at->t_ns != t_ns) {
    // A new time: the chains not given yet hold their previous values.
    AnalogPoint point{t_ns, at == analog_.begin() ? last_nodes_ : std::prev(at)->chains};
    at = analog_.insert(at, point);
  }
  at->chains[mux_input] = nodes;
}

void AdcWaveform::advance_to(int64_t t_ns) {
  if (!closed_) apply_analog_before(t_ns, true);
}

void AdcWaveform::close() {
  if (closed_) return;
  closed_ = true;
  apply_analog_before(t_end_ns_, true);
  analog_.clear();
  at_time(std::numeric_limits<int64_t>::max());  // the last pending time is final now
  model_->fst->close();
  std::error_code error;
  if (!std::filesystem::is_regular_file(file_, error) || std::filesystem::file_size(file_, error) == 0 || error) {
    throw std::runtime_error("waveform: " + file_.string() + " was not written");
  }
}

}  // namespace hil::device
