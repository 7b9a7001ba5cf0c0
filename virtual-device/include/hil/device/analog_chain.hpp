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

class AnalogChain {
 public:
  // Validates every parameter it uses; throws std::invalid_argument naming the channel and the field.
  AnalogChain(const hil::v1::AnalogChannel& channel, const hil::v1::DeviceProfile& profile, std::uint64_t seed);

  // One step of profile.analog_step_ns: input_unit is the sensor's input at the new grid point (m/s²,
  // rad/s or °C). Returns the low-pass output at that grid point, in volts at the ADC mux input.
  // Throws std::invalid_argument if the input is not finite.
  double step(double input_unit);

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
  std::uint64_t steps() const { return steps_; }

  double output_v() const { return filter_.output(); }
  // The sensor output (with its noise) and the gain stage's output (after the rails) of the last step, volts.
  double last_sensor_v() const { return last_sensor_v_; }
  double last_amplifier_v() const { return last_amplifier_v_; }

  // Noise-free pieces of the chain, as step() evaluates them.
  double sensor_v(double input_unit) const;     // with the sensor's range clamp
  double amplifier_v(double sensor_v) const;    // with the rails
  double dc_output_v(double input_unit) const;  // amplifier_v(sensor_v(input)): the DC steady output

  // Standard deviation of the white noise added to the sensor output at each step, in volts.
  double noise_sigma_per_step_v() const { return noise_sigma_per_step_v_; }

  const std::string& name() const { return name_; }
  const hil::v1::ChainErrors& chain_errors() const { return chain_errors_; }
  const SallenKeyLowPass& filter() const { return filter_; }

 private:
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
  double noise_sigma_per_step_v_;
  double dac_trim_v_ = 0.0;
  double sensor_offset_v_ = 0.0;
  double last_sensor_v_ = 0.0;
  double last_amplifier_v_ = 0.0;
  std::uint64_t saturated_steps_ = 0;
  std::uint64_t steps_ = 0;
  hil::v1::ChainErrors chain_errors_;  // before the filter and the offset: both come from it
  double amplifier_offset_v_;
  SallenKeyLowPass filter_;
  Rng rng_;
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
