#include "hil/device/analog_chain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "hil/v1/frames.pb.h"

namespace hil::device {
namespace {

// The proto's "internal step of the analog chain (>= 10 kHz)".
constexpr std::int64_t kMaxAnalogStepNs = 100'000;

std::string channel_label(const hil::v1::AnalogChannel& channel) {
  return channel.name().empty() ? "channel at mux input " + std::to_string(channel.mux_input())
                                : "channel " + channel.name();
}

// Reports "channel acc_x: <field> must be <what>, got <value>".
class Validator {
 public:
  explicit Validator(std::string label) : label_(std::move(label)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& requirement, double value) const {
    throw std::invalid_argument(label_ + ": " + field + " must be " + requirement + ", got " + format(value));
  }

  void finite(double value, const char* field) const {
    if (!std::isfinite(value)) fail(field, "finite", value);
  }
  void positive(double value, const char* field) const {
    if (!std::isfinite(value) || value <= 0.0) fail(field, "finite and > 0", value);
  }
  void non_negative(double value, const char* field) const {
    if (!std::isfinite(value) || value < 0.0) fail(field, "finite and >= 0", value);
  }

 private:
  static std::string format(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", value);
    return text;
  }

  std::string label_;
};

// Fields of the transfer that both the chain and the nominal conversion use.
void validate_transfer(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile,
                       const Validator& check) {
  if (channel.name().empty()) {
    throw std::invalid_argument(channel_label(channel) + ": name must not be empty");
  }
  check.positive(channel.sensitivity_v_per_unit(), "sensitivity_v_per_unit");
  check.finite(channel.null_v(), "null_v");
  check.finite(channel.input_at_null(), "input_at_null");
  check.finite(channel.amplifier_reference_v(), "amplifier_reference_v");
  check.positive(profile.amplifier_gain(), "profile amplifier_gain");
  check.finite(profile.amplifier_output_mid_v(), "profile amplifier_output_mid_v");
}

}  // namespace

// ---------------------------------------------------------------------------------------------

namespace {

SallenKeyLowPass make_filter(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile,
                             const hil::v1::ChainErrors& drawn) {
  const Validator check(channel_label(channel));
  validate_transfer(channel, profile, check);
  check.non_negative(channel.noise_rms_unit(), "noise_rms_unit");
  check.finite(channel.range_min_unit(), "range_min_unit");
  check.finite(channel.range_max_unit(), "range_max_unit");
  if (!(channel.range_min_unit() < channel.range_max_unit())) {
    check.fail("range_max_unit", "> range_min_unit (" + std::to_string(channel.range_min_unit()) + ")",
               channel.range_max_unit());
  }
  check.finite(profile.amplifier_rail_low_v(), "profile amplifier_rail_low_v");
  check.finite(profile.amplifier_rail_high_v(), "profile amplifier_rail_high_v");
  if (!(profile.amplifier_rail_low_v() < profile.amplifier_rail_high_v())) {
    check.fail("profile amplifier_rail_high_v",
               "> amplifier_rail_low_v (" + std::to_string(profile.amplifier_rail_low_v()) + ")",
               profile.amplifier_rail_high_v());
  }
  const double mid_v = profile.amplifier_output_mid_v();
  if (mid_v < profile.amplifier_rail_low_v() || mid_v > profile.amplifier_rail_high_v()) {
    check.fail("profile amplifier_output_mid_v", "within the rails", mid_v);
  }
  if (profile.analog_step_ns() <= 0 || profile.analog_step_ns() > kMaxAnalogStepNs) {
    check.fail("profile analog_step_ns", "in (0, 100000] (a step rate of at least 10 kHz)",
               static_cast<double>(profile.analog_step_ns()));
  }
  check.positive(profile.filter_cutoff_hz(), "profile filter_cutoff_hz");
  check.positive(profile.filter_q(), "profile filter_q");
  // The noise scaling assumes the filter's band lies far below the step rate (docs/analog-chain.md).
  const double step_rate_hz = 1e9 / static_cast<double>(profile.analog_step_ns());
  if (profile.filter_cutoff_hz() > step_rate_hz / 100.0) {
    check.fail("profile filter_cutoff_hz", "<= 1/100 of the step rate (" + std::to_string(step_rate_hz) + " Hz)",
               profile.filter_cutoff_hz());
  }
  return SallenKeyLowPass(drawn.filter_cutoff_hz(), drawn.filter_q(), profile.analog_step_ns());
}

}  // namespace

hil::v1::ChainErrors draw_chain_errors(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile,
                                       std::uint64_t seed) {
  const std::string where = "channel " + channel.name() + ": profile ";
  for (const auto& [value, field] : {std::pair{profile.amplifier_offset_range_v(), "amplifier_offset_range_v"},
                                     std::pair{profile.amplifier_gain_error_range(), "amplifier_gain_error_range"},
                                     std::pair{profile.filter_resistor_tolerance(), "filter_resistor_tolerance"},
                                     std::pair{profile.filter_capacitor_tolerance(), "filter_capacitor_tolerance"}}) {
    if (!(value >= 0.0) || !(value < 0.5)) throw std::invalid_argument(where + field + ": must be in [0, 0.5)");
  }
  const std::uint64_t stream = kChainToleranceStreamBase + channel.mux_input();
  Rng rng = Rng::for_stream(seed, stream);
  auto draw = [&rng](double range) { return range * (2.0 * rng.uniform() - 1.0); };
  // Always draw every value, in this order, so that changing one range does not shift the others.
  const double offset_v = draw(profile.amplifier_offset_range_v());
  const double gain_error = draw(profile.amplifier_gain_error_range());
  const double r1 = draw(profile.filter_resistor_tolerance()), r2 = draw(profile.filter_resistor_tolerance());
  const double c1 = draw(profile.filter_capacitor_tolerance()), c2 = draw(profile.filter_capacitor_tolerance());
  // Relative to the nominal cell: exact 1 when every part is nominal, so an ideal chain is bit-identical.
  const double product = (1.0 + r1) * (1.0 + r2) * (1.0 + c1) * (1.0 + c2);
  hil::v1::ChainErrors e;
  e.set_name(channel.name());
  e.set_amplifier_offset_v(offset_v);
  e.set_amplifier_gain_error(gain_error);
  e.set_filter_cutoff_hz(profile.filter_cutoff_hz() / std::sqrt(product));
  e.set_filter_q(profile.filter_q() * 2.0 * std::sqrt(product) / ((2.0 + r1 + r2) * (1.0 + c2)));
  e.set_rng_stream(stream);
  return e;
}

AnalogChain::AnalogChain(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile,
                         std::uint64_t seed)
    : name_(channel.name()),
      sensitivity_v_per_unit_(channel.sensitivity_v_per_unit()),
      null_v_(channel.null_v()),
      input_at_null_(channel.input_at_null()),
      range_min_unit_(channel.range_min_unit()),
      range_max_unit_(channel.range_max_unit()),
      amplifier_reference_v_(channel.amplifier_reference_v()),
      gain_(profile.amplifier_gain()),
      output_mid_v_(profile.amplifier_output_mid_v()),
      rail_low_v_(profile.amplifier_rail_low_v()),
      rail_high_v_(profile.amplifier_rail_high_v()),
      supply_v_(profile.supply_v()),
      chain_errors_(draw_chain_errors(channel, profile, seed)),
      amplifier_offset_v_(chain_errors_.amplifier_offset_v()),
      filter_(make_filter(channel, profile, chain_errors_)),
      rng_(Rng::for_stream(seed, kAnalogNoiseStreamBase + channel.mux_input())) {
  gain_ *= 1.0 + chain_errors_.amplifier_gain_error();
  // White noise of variance sigma² per step, linearly interpolated, has the one-sided density
  // 2 sigma² h at low frequency; through |H|² it gives the variance 2 sigma² h ENBW. Setting that to
  // (e_r S)² makes the in-band RMS e_r, whatever the step h.
  const double step_rate_hz = 1.0 / filter_.step_s();
  noise_sigma_per_step_v_ = channel.noise_rms_unit() * sensitivity_v_per_unit_ *
                            std::sqrt(step_rate_hz / (2.0 * filter_.noise_bandwidth_hz()));
  reset_steady(std::clamp(input_at_null_, range_min_unit_, range_max_unit_));
}

double AnalogChain::sensor_v(double input_unit) const {
  const double clamped = std::clamp(input_unit, range_min_unit_, range_max_unit_);
  return null_v_ + sensitivity_v_per_unit_ * (clamped - input_at_null_) + sensor_offset_v_;
}

double AnalogChain::amplifier_v(double sensor_v) const {
  const double unclipped = output_mid_v_ + gain_ * (sensor_v - (amplifier_reference_v_ + dac_trim_v_) + amplifier_offset_v_);
  return std::clamp(unclipped, rail_low_v_, rail_high_v_);
}

double AnalogChain::dc_output_v(double input_unit) const { return amplifier_v(sensor_v(input_unit)); }

double AnalogChain::clipped_to_rails(double amplifier_v) {
  if (amplifier_v > rail_high_v_ || amplifier_v < rail_low_v_) ++saturated_steps_;
  return std::clamp(amplifier_v, rail_low_v_, rail_high_v_);
}

double AnalogChain::step(double input_unit) {
  if (!std::isfinite(input_unit)) {
    throw std::invalid_argument("channel " + name_ + ": input is not finite");
  }
  if (input_unit < range_min_unit_ || input_unit > range_max_unit_) ++over_range_steps_;
  double v_sensor = sensor_v(input_unit);
  // A noiseless chain draws nothing, so that it costs nothing.
  if (noise_sigma_per_step_v_ > 0.0) v_sensor += noise_sigma_per_step_v_ * rng_.normal();
  last_sensor_v_ = v_sensor;
  const double v_amp =
      clipped_to_rails(output_mid_v_ + gain_ * (v_sensor - (amplifier_reference_v_ + dac_trim_v_) + amplifier_offset_v_));
  last_amplifier_v_ = v_amp;
  ++steps_;
  return filter_.step(v_amp);
}

double AnalogChain::step(double input_unit, const ChainFaultEffects& f) {
  if (f == ChainFaultEffects{} && capacitor_factor_ == 1.0) return step(input_unit);
  if (!std::isfinite(input_unit)) {
    throw std::invalid_argument("channel " + name_ + ": input is not finite");
  }
  if (f.capacitor_factor != capacitor_factor_) set_capacitor_factor(f.capacitor_factor);
  // The sensor's own noise is drawn whatever the fault, so that its stream stays in step with the
  // fault-free run's and a transient fault's aftermath is that run's again.
  const double noise_v = noise_sigma_per_step_v_ > 0.0 ? noise_sigma_per_step_v_ * rng_.normal() : 0.0;
  double v_sensor = 0.0;
  switch (f.sensor_output) {
    case ChainFaultEffects::SensorOutput::kSensor: {
      if (input_unit < range_min_unit_ || input_unit > range_max_unit_) ++over_range_steps_;
      const double clamped = std::clamp(input_unit, range_min_unit_, range_max_unit_);
      v_sensor = null_v_ + sensitivity_v_per_unit_ * f.sensitivity_factor * (clamped - input_at_null_) + sensor_offset_v_ +
                 sensitivity_v_per_unit_ * f.sensor_offset_unit + noise_v + f.sensor_noise_v;
      break;
    }
    case ChainFaultEffects::SensorOutput::kHeld: v_sensor = f.held_sensor_v; break;
    // docs/fault-injection.md: the difference amplifier's non-inverting divider ends at the output mid
    // reference, so with nothing driving its input the stage sees exactly that voltage there.
    case ChainFaultEffects::SensorOutput::kFloating: v_sensor = output_mid_v_; break;
    case ChainFaultEffects::SensorOutput::kPulledToSupply: v_sensor = supply_v_; break;
  }
  last_sensor_v_ = v_sensor;
  double v_amp = 0.0;
  switch (f.amplifier_output) {
    case ChainFaultEffects::AmplifierOutput::kAmplified:
      v_amp = clipped_to_rails(output_mid_v_ + gain_ * (v_sensor - (amplifier_reference_v_ + dac_trim_v_) +
                                                      amplifier_offset_v_ + f.amplifier_offset_v));
      break;
    // A short forces the node: the op-amp is not clipping, so these steps are not counted as saturated.
    case ChainFaultEffects::AmplifierOutput::kShortedToGround: v_amp = 0.0; break;
    case ChainFaultEffects::AmplifierOutput::kShortedToSupply: v_amp = supply_v_; break;
    case ChainFaultEffects::AmplifierOutput::kInputOpen:
      v_amp = rail_high_v_;
      ++saturated_steps_;
      break;
  }
  last_amplifier_v_ = v_amp;
  ++steps_;
  return filter_.step(v_amp);
}

double AnalogChain::per_step_sigma_v(double rms_unit) const {
  // In the band of this trial's parts, whatever a capacitor fault does to the filter meanwhile.
  const double step_rate_hz = 1.0 / filter_.step_s();
  const double noise_bandwidth_hz = std::numbers::pi * chain_errors_.filter_q() * chain_errors_.filter_cutoff_hz() / 2.0;
  return rms_unit * sensitivity_v_per_unit_ * std::sqrt(step_rate_hz / (2.0 * noise_bandwidth_hz));
}

double AnalogChain::reading_v(double input_unit) const {
  const double clamped = std::clamp(input_unit, range_min_unit_, range_max_unit_);
  return null_v_ + sensitivity_v_per_unit_ * (clamped - input_at_null_);
}

void AnalogChain::set_capacitor_factor(double factor) {
  if (!std::isfinite(factor) || factor <= 0.0) {
    throw std::invalid_argument("channel " + name_ + ": capacitor factor must be finite and > 0");
  }
  // Both capacitors × k: w0 = 1/sqrt(R1 R2 C1 C2) ÷ k, Q = sqrt(R1 R2 C1 C2)/((R1 + R2) C2) unchanged.
  SallenKeyLowPass shifted(chain_errors_.filter_cutoff_hz() / factor, chain_errors_.filter_q(), filter_.step_ns());
  shifted.continue_from(filter_);
  filter_ = shifted;
  capacitor_factor_ = factor;
}

void AnalogChain::reset_steady(double input_unit) {
  if (!std::isfinite(input_unit)) {
    throw std::invalid_argument("channel " + name_ + ": input is not finite");
  }
  filter_.reset_steady(dc_output_v(input_unit));
}

void AnalogChain::reset_at_rest(double rest_input_unit, double first_input_unit) {
  if (!std::isfinite(rest_input_unit) || !std::isfinite(first_input_unit)) {
    throw std::invalid_argument("channel " + name_ + ": input is not finite");
  }
  filter_.reset_at_rest(dc_output_v(rest_input_unit), dc_output_v(first_input_unit));
}

void AnalogChain::set_dac_trim_v(double trim_v) {
  if (!std::isfinite(trim_v)) {
    throw std::invalid_argument("channel " + name_ + ": dac trim is not finite");
  }
  dac_trim_v_ = trim_v;
}

// ---------------------------------------------------------------------------------------------

NominalConversion::NominalConversion(const hil::v1::AnalogChannel& channel,
                                     const hil::v1::DeviceProfile& profile)
    : name_(channel.name()),
      sensitivity_v_per_unit_(channel.sensitivity_v_per_unit()),
      null_v_(channel.null_v()),
      input_at_null_(channel.input_at_null()),
      amplifier_reference_v_(channel.amplifier_reference_v()),
      gain_(profile.amplifier_gain()),
      output_mid_v_(profile.amplifier_output_mid_v()) {
  const Validator check(channel_label(channel));
  validate_transfer(channel, profile, check);
  check.positive(profile.adc_reference_v(), "profile adc_reference_v");
  if (profile.adc_bits() < 1 || profile.adc_bits() > 24) {
    check.fail("profile adc_bits", "in [1, 24]", profile.adc_bits());
  }
  code_count_ = std::uint32_t{1} << profile.adc_bits();
  lsb_v_ = profile.adc_reference_v() / static_cast<double>(code_count_);
  unit_to_v_ = gain_ * sensitivity_v_per_unit_;
}

double NominalConversion::code_to_adc_v(std::uint32_t code) const {
  if (code >= code_count_) {
    throw std::out_of_range("channel " + name_ + ": ADC code " + std::to_string(code) + " beyond " +
                            std::to_string(code_count_ - 1));
  }
  return (static_cast<double>(code) + 0.5) * lsb_v_;
}

double NominalConversion::code_to_unit(std::uint32_t code, double dac_trim_v) const {
  return adc_v_to_unit(code_to_adc_v(code), dac_trim_v);
}

double NominalConversion::adc_v_to_unit(double adc_v, double dac_trim_v) const {
  const double sensor_v = (adc_v - output_mid_v_) / gain_ + amplifier_reference_v_ + dac_trim_v;
  return (sensor_v - null_v_) / sensitivity_v_per_unit_ + input_at_null_;
}

double NominalConversion::unit_to_adc_v(double input_unit, double dac_trim_v) const {
  const double sensor_v = null_v_ + sensitivity_v_per_unit_ * (input_unit - input_at_null_);
  return output_mid_v_ + gain_ * (sensor_v - (amplifier_reference_v_ + dac_trim_v));
}

}  // namespace hil::device
