// One analog chain of the device: sensor -> gain stage -> Sallen-Key low-pass -> ADC mux input.
// Equations, units and the noise interpretation: docs/analog-chain.md.
#pragma once

#include <cstdint>
#include <string>

#include "hil/device/butterworth.hpp"
#include "hil/device/rng.hpp"

#include "hil/v1/frames.pb.h"

namespace hil::device {

// Rng stream of a chain's sensor noise: kAnalogNoiseStreamBase + mux_input. Other device models must
// draw from streams outside [kAnalogNoiseStreamBase, kAnalogNoiseStreamBase + 2^32).
inline constexpr std::uint64_t kAnalogNoiseStreamBase = 0x414E'414C'0000'0000ULL;  // "ANAL"

// Rng stream of a chain's electronics draws: kChainToleranceStreamBase + mux_input.
inline constexpr std::uint64_t kChainToleranceStreamBase = 0x454C'4543'0000'0000ULL;  // "ELEC"

// The electronics of one chain for one trial: the gain stage's offset and gain error, and the cut-off and
// Q of the Sallen-Key cell built from drawn parts (unity-gain cell, R1 = R2 and C1 = 4 Q² C2 nominal:
// ω0 = 1 / sqrt(R1 R2 C1 C2), Q = sqrt(R1 R2 C1 C2) / ((R1 + R2) C2)).
hil::v1::ChainErrors draw_chain_errors(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile,
                                       std::uint64_t seed);

// What the active faults do to one chain at a grid point (docs/fault-injection.md, "Device"): composed by
// the device's fault set (device_faults.hpp), applied by AnalogChain::step(input, effects). The default
// value is the fault-free chain.
struct ChainFaultEffects {
  enum class SensorOutput {
    kSensor,          // what the sensor senses (with the changes below)
    kHeld,            // a fixed voltage: held_sensor_v (stuck sensors)
    kFloating,        // the sensor's pin disconnected: the amplifier input rests where its divider pulls it
    kPulledToSupply,  // the LM335 open: its bias resistor pulls the node to the supply
  };
  enum class AmplifierOutput {
    kAmplified,        // the gain stage works (with amplifier_offset_v)
    kShortedToGround,  // its output node at 0 V
    kShortedToSupply,  // at supply_v
    kInputOpen,        // its non-inverting input floats up: the output at its high rail
  };
  SensorOutput sensor_output = SensorOutput::kSensor;
  double held_sensor_v = 0.0;        // kHeld: the sensor output, V
  double sensitivity_factor = 1.0;   // on the sensor's sensitivity
  double sensor_offset_unit = 0.0;   // added to the sensor's output after its range clamp, input unit
  double sensor_noise_v = 0.0;       // extra noise at the sensor output in this step, V
  AmplifierOutput amplifier_output = AmplifierOutput::kAmplified;
  double amplifier_offset_v = 0.0;   // input-referred, on top of the trial's own offset
  double capacitor_factor = 1.0;     // on both filter capacitors: the cut-off ÷ this, Q unchanged
  bool operator==(const ChainFaultEffects&) const = default;
};

class AnalogChain {
 public:
  // Validates every parameter it uses; throws std::invalid_argument naming the channel and the field.
  AnalogChain(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile, std::uint64_t seed);

  // One step of profile.analog_step_ns: input_unit is the sensor's input at the new grid point (m/s²,
  // rad/s or °C). Returns the low-pass output at that grid point, in volts at the ADC mux input.
  // Throws std::invalid_argument if the input is not finite.
  double step(double input_unit);
  // The same step with faults acting (a default `effects` gives step(input_unit), bit for bit).
  double step(double input_unit, const ChainFaultEffects& effects);

  // Noise-free DC steady state for a constant input (no start transient). Counts nothing.
  void reset_steady(double input_unit);
  // Powered up at rest (steady for rest_input_unit) with the input already at first_input_unit.
  void reset_at_rest(double rest_input_unit, double first_input_unit);

  // The sensor's output offset (its own errors and thermal drift), in the input unit: added to the output
  // after the range clamp, because a drifting null does not change what the sensor can measure.
  void set_sensor_offset_unit(double offset_unit) { sensor_offset_v_ = sensitivity_v_per_unit_ * offset_unit; }

  // The DAC output, as volts added to the amplifier reference (the device converts codes to volts).
  // Takes effect from the next step on.
  void set_dac_trim_v(double trim_v);
  double dac_trim_v() const { return dac_trim_v_; }

  // Steps whose amplifier output was beyond a rail and clipped.
  std::uint64_t saturated_steps() const { return saturated_steps_; }
  // Steps whose input was beyond the sensor's measuring range, so that the sensor clamped it.
  std::uint64_t over_range_steps() const { return over_range_steps_; }
  std::uint64_t steps() const { return steps_; }

  double output_v() const { return filter_.output(); }
  // Noise-free pieces of the chain, as step() evaluates them.
  double sensor_v(double input_unit) const;     // with the sensor's range clamp
  double amplifier_v(double sensor_v) const;    // with the rails
  double dc_output_v(double input_unit) const;  // amplifier_v(sensor_v(input)): the DC steady output

  // Standard deviation of the white noise added to the sensor output at each step, in volts.
  double noise_sigma_per_step_v() const { return noise_sigma_per_step_v_; }
  // The per-step standard deviation, in volts at the sensor output, of a noise of RMS rms_unit in the
  // chain's band (the meaning of noise_rms_unit, docs/analog-chain.md).
  double per_step_sigma_v(double rms_unit) const;

  // The sensor output and the amplifier output of the last step (V), and a sensor output read back in
  // the input unit (the inverse of the sensor's nominal transfer, its offset included).
  double last_sensor_v() const { return last_sensor_v_; }
  double last_amplifier_v() const { return last_amplifier_v_; }
  double sensor_v_to_unit(double sensor_v) const { return (sensor_v - null_v_) / sensitivity_v_per_unit_ + input_at_null_; }
  // The sensor output of a sensor that reads exactly input_unit (its range clamp, no offset), V.
  double reading_v(double input_unit) const;
  double supply_v() const { return supply_v_; }
  double amplifier_gain() const { return gain_; }
  double output_mid_v() const { return output_mid_v_; }
  double capacitor_factor() const { return capacitor_factor_; }

  const std::string& name() const { return name_; }
  const hil::v1::ChainErrors& chain_errors() const { return chain_errors_; }
  const SallenKeyLowPass& filter() const { return filter_; }

 private:
  // The gain stage's output limited to its rails; a step beyond one counts as saturated.
  double clipped_to_rails(double amplifier_v);

  std::string name_;
  double sensitivity_v_per_unit_;
  double null_v_;
  double input_at_null_;
  double range_min_unit_;
  double range_max_unit_;
  double amplifier_reference_v_;
  double gain_;
  double output_mid_v_;
  double rail_low_v_;
  double rail_high_v_;
  double supply_v_;
  double noise_sigma_per_step_v_;
  double last_sensor_v_ = 0.0;
  double last_amplifier_v_ = 0.0;
  double capacitor_factor_ = 1.0;  // the filter's capacitors relative to this trial's parts
  double dac_trim_v_ = 0.0;
  double sensor_offset_v_ = 0.0;
  std::uint64_t saturated_steps_ = 0;
  std::uint64_t over_range_steps_ = 0;
  std::uint64_t steps_ = 0;
  hil::v1::ChainErrors chain_errors_;  // before the filter and the offset: both come from it
  double amplifier_offset_v_;
  SallenKeyLowPass filter_;
  Rng rng_;

  void set_capacitor_factor(double factor);
};

// The noise-free chain inverted at DC with a profile's nominal values, for decoding ADC codes:
// code -> ADC input volts (code + 0.5) Vref / 2^bits (the centre of the code's bin) -> amplifier input
// (V - mid) / G + reference + trim -> input unit (V_s - null) / sensitivity + input_at_null.
// Ignores the rails and the sensor range: a code at either end of the scale decodes to the clipped value.
class NominalConversion {
 public:
  // Validates the fields it uses, like AnalogChain (plus adc_reference_v and adc_bits).
  NominalConversion(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile);

  // Throw std::out_of_range for a code >= 2^adc_bits.
  double code_to_adc_v(std::uint32_t code) const;
  double code_to_unit(std::uint32_t code, double dac_trim_v = 0.0) const;

  double adc_v_to_unit(double adc_v, double dac_trim_v = 0.0) const;
  double unit_to_adc_v(double input_unit, double dac_trim_v = 0.0) const;  // the forward DC transfer

  double lsb_v() const { return lsb_v_; }                  // one code at the ADC input
  double lsb_unit() const { return lsb_v_ / unit_to_v_; }  // one code in the input unit
  std::uint32_t code_count() const { return code_count_; }

 private:
  std::string name_;
  double lsb_v_;
  std::uint32_t code_count_;
  double unit_to_v_;  // G * sensitivity: ADC volts per input unit
  double sensitivity_v_per_unit_;
  double null_v_;
  double input_at_null_;
  double amplifier_reference_v_;
  double gain_;
  double output_mid_v_;
};

}  // namespace hil::device
