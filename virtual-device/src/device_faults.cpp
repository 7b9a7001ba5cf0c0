#include "hil/device/device_faults.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace hil::device {

namespace {

using Kind = hil::v1::Fault::Kind;
using hil::v1::Fault;

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

const char* unit_of(hil::v1::ChannelKind kind) {
  switch (kind) {
    case hil::v1::CHANNEL_KIND_ACCELEROMETER: return "m/s²";
    case hil::v1::CHANNEL_KIND_GYROSCOPE: return "rad/s";
    case hil::v1::CHANNEL_KIND_THERMAL: return "°C";
    default: return "";
  }
}

bool is_sensor_kind(Kind k) { return k >= Fault::KIND_SENSOR_STUCK_AT && k <= Fault::KIND_SENSOR_DISCONNECTED; }
bool is_chain_kind(Kind k) { return k >= Fault::KIND_AMPLIFIER_SHORT_TO_GROUND && k <= Fault::KIND_AMPLIFIER_OFFSET_STEP; }
bool is_adc_kind(Kind k) { return k >= Fault::KIND_ADC_SAR_BIT_STUCK_0 && k <= Fault::KIND_ADC_NO_END_OF_CONVERSION; }
bool is_thermal_kind(Kind k) { return k >= Fault::KIND_THERMAL_STUCK && k <= Fault::KIND_THERMAL_OFFSET; }

// Empty, or why the device cannot apply `f` on this profile.
std::string rejection(const Fault& f, const hil::v1::DeviceProfile& profile, int* channel) {
  if (std::string window = fault_window_error(f); !window.empty()) return window;
  const Kind k = f.kind();
  *channel = -1;
  if (is_adc_kind(k)) {
    if (f.target() != "adc") return "target '" + f.target() + "' is not the ADC ('adc')";
  } else {
    for (int c = 0; c < profile.channels_size(); ++c) {
      if (profile.channels(c).name() == f.target()) *channel = c;
    }
    if (*channel < 0) return "target '" + f.target() + "' is not a channel of profile '" + profile.name() + "'";
    if (is_thermal_kind(k) && profile.channels(*channel).kind() != hil::v1::CHANNEL_KIND_THERMAL) {
      return "target '" + f.target() + "' is not a thermal channel";
    }
  }
  const auto finite = [&](double v, const char* field) { return std::isfinite(v) ? std::string() : std::string(field) + " must be finite"; };
  switch (k) {
    case Fault::KIND_SENSOR_STUCK_AT:
    case Fault::KIND_SENSOR_OFFSET_STEP:
    case Fault::KIND_SENSOR_GAIN_CHANGE:
    case Fault::KIND_AMPLIFIER_OFFSET_STEP:
    case Fault::KIND_ADC_COMPARATOR_OFFSET:
    case Fault::KIND_THERMAL_OFFSET: return finite(f.value(), "value");
    case Fault::KIND_SENSOR_OFFSET_DRIFT: return finite(f.rate_per_s(), "rate_per_s");
    case Fault::KIND_SENSOR_NOISE_BURST:
      return std::isfinite(f.value()) && f.value() >= 0 ? "" : "value (noise RMS) must be finite and >= 0";
    case Fault::KIND_FILTER_CUTOFF_SHIFT:
      return std::isfinite(f.value()) && f.value() > 0 ? "" : "value (capacitor factor) must be finite and > 0";
    case Fault::KIND_ADC_SAR_BIT_STUCK_0:
    case Fault::KIND_ADC_SAR_BIT_STUCK_1:
      return f.bit() < SarAdc::kCodeBits ? "" : "bit " + std::to_string(f.bit()) + " is not a bit of the 12-bit SAR register (0 … 11)";
    case Fault::KIND_ADC_REFERENCE_DROP:
      return std::isfinite(f.value()) && f.value() < profile.adc_reference_v()
                 ? ""
                 : "value (reference drop) must be finite and below the reference, " + number(profile.adc_reference_v()) + " V";
    default: return {};
  }
}

}  // namespace

bool is_device_fault_kind(Kind kind) {
  return is_sensor_kind(kind) || is_chain_kind(kind) || is_adc_kind(kind) || is_thermal_kind(kind);
}

DeviceFaults::DeviceFaults(const google::protobuf::RepeatedPtrField<Fault>& faults,
                           const hil::v1::DeviceProfile& profile,
                           google::protobuf::RepeatedPtrField<hil::v1::FaultRejected>* rejected)
    : profile_(profile), chain_faults_(static_cast<size_t>(profile.channels_size())) {
  std::vector<Fault> kept;
  std::vector<int> channel_of;
  for (const auto& f : faults) {
    if (!is_device_fault_kind(f.kind())) continue;  // another node's
    int channel = -1;
    if (std::string reason = rejection(f, profile, &channel); !reason.empty()) {
      auto* r = rejected->Add();
      r->set_id(f.id());
      r->set_reason(hil::v1::Fault::Kind_Name(f.kind()) + ": " + reason);
      continue;
    }
    kept.push_back(f);
    channel_of.push_back(channel);
  }
  for (size_t i = 0; i < kept.size(); ++i) {
    if (channel_of[i] < 0) {
      adc_faults_.push_back(i);
    } else {
      ChainFault cf{i};
      cf.noise = Rng::for_stream(kept[i].draw_seed(), kFaultNoiseStream);
      chain_faults_[static_cast<size_t>(channel_of[i])].push_back(cf);
    }
  }
  schedule_ = FaultSchedule(std::move(kept));
}

ChainFaultEffects DeviceFaults::chain_effects(size_t c, int64_t t_ns, const AnalogChain& chain) {
  ChainFaultEffects fx;
  using Sensor = ChainFaultEffects::SensorOutput;
  using Amplifier = ChainFaultEffects::AmplifierOutput;
  for (auto& cf : chain_faults_[c]) {
    const Fault& f = schedule_.fault(cf.index);
    if (schedule_.evaluate(cf.index, t_ns) == FaultSchedule::Change::kStarted && !schedule_.confirmed(cf.index)) {
      // "Its last value": the sensor output of the grid point before the fault's first one.
      cf.held_sensor_v = chain.last_sensor_v();
      confirm_chain_fault(cf, c, t_ns, chain);
    }
    if (!schedule_.active(cf.index)) continue;
    // Several faults on one chain: offsets add, factors multiply, and of the ones that replace a
    // node's voltage the later in the list wins.
    switch (f.kind()) {
      case Fault::KIND_SENSOR_STUCK_AT:
        fx.sensor_output = Sensor::kHeld;
        fx.held_sensor_v = chain.reading_v(f.value());
        break;
      case Fault::KIND_SENSOR_STUCK_LAST:
      case Fault::KIND_THERMAL_STUCK:
        fx.sensor_output = Sensor::kHeld;
        fx.held_sensor_v = cf.held_sensor_v;
        break;
      case Fault::KIND_SENSOR_OFFSET_STEP:
      case Fault::KIND_THERMAL_OFFSET: fx.sensor_offset_unit += f.value(); break;
      case Fault::KIND_SENSOR_OFFSET_DRIFT:
        fx.sensor_offset_unit += f.rate_per_s() * static_cast<double>(t_ns - f.start_ns()) * 1e-9;
        break;
      case Fault::KIND_SENSOR_GAIN_CHANGE: fx.sensitivity_factor *= f.value(); break;
      case Fault::KIND_SENSOR_NOISE_BURST: fx.sensor_noise_v += chain.per_step_sigma_v(f.value()) * cf.noise.normal(); break;
      case Fault::KIND_SENSOR_DISCONNECTED: fx.sensor_output = Sensor::kFloating; break;
      case Fault::KIND_THERMAL_OPEN: fx.sensor_output = Sensor::kPulledToSupply; break;
      case Fault::KIND_AMPLIFIER_SHORT_TO_GROUND: fx.amplifier_output = Amplifier::kShortedToGround; break;
      case Fault::KIND_AMPLIFIER_SHORT_TO_SUPPLY: fx.amplifier_output = Amplifier::kShortedToSupply; break;
      case Fault::KIND_AMPLIFIER_OPEN_INPUT: fx.amplifier_output = Amplifier::kInputOpen; break;
      case Fault::KIND_FILTER_CUTOFF_SHIFT: fx.capacitor_factor *= f.value(); break;
      case Fault::KIND_AMPLIFIER_OFFSET_STEP: fx.amplifier_offset_v += f.value(); break;
      default: break;
    }
  }
  return fx;
}

void DeviceFaults::confirm_chain_fault(const ChainFault& cf, size_t c, int64_t t_ns, const AnalogChain& chain) {
  const Fault& f = schedule_.fault(cf.index);
  const auto& channel = profile_.channels(static_cast<int>(c));
  const std::string unit = unit_of(channel.kind());
  const std::string read = "read " + number(chain.sensor_v_to_unit(chain.last_sensor_v())) + " " + unit;
  const std::string sensor = channel.name() + (channel.kind() == hil::v1::CHANNEL_KIND_THERMAL ? " LM335" : " sensor");
  const std::string amplifier = channel.name() + " amplifier";
  std::string location = sensor, what;
  const double lsb_v = profile_.adc_reference_v() / 4096.0;
  switch (f.kind()) {
    case Fault::KIND_SENSOR_STUCK_AT: what = "stuck at " + number(f.value()) + " " + unit + " (" + read + ")"; break;
    case Fault::KIND_SENSOR_STUCK_LAST:
    case Fault::KIND_THERMAL_STUCK:
      what = "stuck at its last reading, " + number(chain.sensor_v_to_unit(cf.held_sensor_v)) + " " + unit;
      break;
    case Fault::KIND_SENSOR_OFFSET_STEP:
    case Fault::KIND_THERMAL_OFFSET: what = "offset " + number(f.value()) + " " + unit + " (" + read + ")"; break;
    case Fault::KIND_SENSOR_OFFSET_DRIFT:
      what = "offset drifting at " + number(f.rate_per_s()) + " " + unit + " per s (" + read + ")";
      break;
    case Fault::KIND_SENSOR_GAIN_CHANGE:
      what = "sensitivity × " + number(f.value()) + ": " + number(channel.sensitivity_v_per_unit()) + " → " +
             number(channel.sensitivity_v_per_unit() * f.value()) + " V per " + unit + " (" + read + ")";
      break;
    case Fault::KIND_SENSOR_NOISE_BURST:
      what = "noise of " + number(f.value()) + " " + unit + " RMS in band (" + number(chain.per_step_sigma_v(f.value())) +
             " V per step at the sensor output), draw_seed " + std::to_string(f.draw_seed()) + " (" + read + ")";
      break;
    case Fault::KIND_SENSOR_DISCONNECTED:
      what = "disconnected: the amplifier input rests at its divider's " + number(chain.output_mid_v()) + " V (" + read + ")";
      break;
    case Fault::KIND_THERMAL_OPEN:
      what = "open: its bias resistor pulls the node to the " + number(chain.supply_v()) + " V supply (" + read + ")";
      break;
    case Fault::KIND_AMPLIFIER_SHORT_TO_GROUND:
    case Fault::KIND_AMPLIFIER_SHORT_TO_SUPPLY:
    case Fault::KIND_AMPLIFIER_OPEN_INPUT: {
      location = amplifier;
      const bool ground = f.kind() == Fault::KIND_AMPLIFIER_SHORT_TO_GROUND;
      const bool supply = f.kind() == Fault::KIND_AMPLIFIER_SHORT_TO_SUPPLY;
      what = ground   ? "output shorted to ground: 0 V"
             : supply ? "output shorted to the supply: " + number(chain.supply_v()) + " V"
                      : "input open: the output at its high rail";
      what += " (was " + number(chain.last_amplifier_v()) + " V)";
      break;
    }
    case Fault::KIND_FILTER_CUTOFF_SHIFT: {
      location = channel.name() + " filter";
      const double fc = chain.chain_errors().filter_cutoff_hz();
      what = "capacitors × " + number(f.value()) + ": cut-off " + number(fc) + " Hz → " + number(fc / f.value()) + " Hz";
      break;
    }
    case Fault::KIND_AMPLIFIER_OFFSET_STEP:
      location = amplifier;
      what = "input-referred offset + " + number(f.value()) + " V: output + " + number(chain.amplifier_gain() * f.value()) +
             " V (" + number(chain.amplifier_gain() * f.value() / lsb_v) + " LSB)";
      break;
    default: break;
  }
  schedule_.confirm(cf.index, t_ns, location, what);
}

int64_t DeviceFaults::next_adc_change_ns(int64_t t_ns) const {
  int64_t next = kNeverNs;
  for (size_t i : adc_faults_) next = std::min(next, next_fault_window_change_ns(schedule_.fault(i), t_ns));
  return next;
}

SarAdc::Faults DeviceFaults::adc_faults_at(int64_t t_ns, const SarAdc& adc) {
  SarAdc::Faults out;
  // The records carry the clock edge from which the converter runs with the change.
  const int64_t edge_ns = adc.edge_time_ns(adc.first_edge_at_or_after(t_ns));
  for (size_t i : adc_faults_) {
    if (schedule_.evaluate(i, t_ns, edge_ns) == FaultSchedule::Change::kStarted && !schedule_.confirmed(i)) {
      confirm_adc_fault(i, edge_ns, adc);
    }
    if (!schedule_.active(i)) continue;
    const Fault& f = schedule_.fault(i);
    switch (f.kind()) {
      case Fault::KIND_ADC_SAR_BIT_STUCK_0: out.stuck0_mask |= static_cast<uint16_t>(1u << f.bit()); break;
      case Fault::KIND_ADC_SAR_BIT_STUCK_1: out.stuck1_mask |= static_cast<uint16_t>(1u << f.bit()); break;
      case Fault::KIND_ADC_COMPARATOR_OFFSET: out.comparator_offset_v += f.value(); break;
      case Fault::KIND_ADC_REFERENCE_DROP: out.reference_drop_v += f.value(); break;
      case Fault::KIND_ADC_NO_END_OF_CONVERSION: out.no_end_of_conversion = true; break;
      default: break;
    }
  }
  // Two reference drops that together leave no reference: the reference sits at (just above) 0 V.
  out.reference_drop_v = std::min(out.reference_drop_v, std::nextafter(profile_.adc_reference_v(), 0.0));
  return out;
}

void DeviceFaults::confirm_adc_fault(size_t i, int64_t t_ns, const SarAdc& adc) {
  const Fault& f = schedule_.fault(i);
  const double vref = profile_.adc_reference_v();
  const double lsb_v = vref / 4096.0;
  switch (f.kind()) {
    case Fault::KIND_ADC_SAR_BIT_STUCK_0:
    case Fault::KIND_ADC_SAR_BIT_STUCK_1: {
      const int stuck = f.kind() == Fault::KIND_ADC_SAR_BIT_STUCK_1 ? 1 : 0;
      const int old_bit = (adc.last_result_code() >> f.bit()) & 1;
      schedule_.confirm(i, t_ns, "SAR bit " + std::to_string(f.bit()),
                        "SAR result bit " + std::to_string(f.bit()) + " stuck at " + std::to_string(stuck) +
                            " (it read " + std::to_string(old_bit) + " in the last code, " +
                            std::to_string(adc.last_result_code()) + ")",
                        old_bit, stuck);
      break;
    }
    case Fault::KIND_ADC_COMPARATOR_OFFSET:
      schedule_.confirm(i, t_ns, "ADC comparator",
                        "offset + " + number(f.value()) + " V: codes " + number(-f.value() / lsb_v) + " LSB");
      break;
    case Fault::KIND_ADC_REFERENCE_DROP:
      schedule_.confirm(i, t_ns, "ADC reference",
                        "reference " + number(vref) + " V → " + number(vref - f.value()) + " V: codes × " +
                            number(vref / (vref - f.value())));
      break;
    case Fault::KIND_ADC_NO_END_OF_CONVERSION:
      schedule_.confirm(i, t_ns, "ADC end of conversion",
                        "conversions never end: the scan under way stays busy, triggers overrun it");
      break;
    default: break;
  }
}

void DeviceFaults::take_records(google::protobuf::RepeatedPtrField<hil::v1::FaultApplied>& out) {
  for (auto& r : schedule_.take_records()) *out.Add() = std::move(r);
}

}  // namespace hil::device
