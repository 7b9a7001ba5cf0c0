# Device profile "worn": the "paper" profile with every random error source five times larger, as a
# unit after years of use and drops might be [assumption: a stress case, not a figure of the paper].
# Everything else, with its source, as in paper.yaml.
# Sources in brackets: [II.B] is section II.B of the paper; [assumption] is our choice where the paper
# is silent, with its reason in docs/device-profile.md. Units are in the field names; the loader
# converts g, deg/s and mV to SI.
name: worn
supply_v: 5.0                    # [assumption] single 5 V supply for sensors, op-amps and the MCU
analog_step_ns: 100000           # [assumption] 10 kHz internal step of the analog chains (>= 10 kHz)
amplifier:
  gain: 10                       # [II.B] "seven amplifiers (G = 10)"
  output_mid_v: 2.5              # [assumption] output reference at half the ADC span
  rail_low_v: 0.05               # [assumption] rail-to-rail output op-amp on 5 V
  rail_high_v: 4.95
  offset_range_mv: 2.5            # [assumption] input-referred offset of a precision op-amp, per trial
  gain_error_range: 5.0e-3        # [assumption] G set by 0.1 % resistors, per trial
filter:
  cutoff_hz: 14                  # [II.B] "Butterworth Low Pass Filter response at a cutoff frequency of 14 Hz"
  q: 0.7071067811865476          # [II.B] second-order Butterworth (Sallen-Key VCVS cell): Q = 1/sqrt(2)
  resistor_tolerance: 0.05       # [assumption] 1 % resistors and 5 % capacitors move fc and Q per trial
  capacitor_tolerance: 0.2
adc:
  bits: 12                       # [II.B] "a microcontroller that features a 12 b A/D converter"
  reference_v: 5.0               # [assumption] ratiometric to the supply
  clock_hz: 1.0e6                # [assumption] SAR clock; 14 cycles per channel (docs/adc.md)
  # [assumption] datasheet class of a 12-bit MCU ADC of the period, drawn per trial; the reference is the
  # supply, as the sensors' (ratiometric): no reference error in the paper profile.
  offset_range_lsb: 10
  gain_error_range: 1.0e-2
  reference_error_range: 0.01
  inl_bow_range_lsb: 5
  dnl_rms_lsb: 0.5
  aperture_delay_ns: 500
  aperture_jitter_rms_ns: 5
dac:
  reference_v: 5.0               # [II.B] "an 8 b D/A converter"; [assumption] its use: gyro reference trim
  trim_span_v: 0.3               # [assumption] 256 codes move the gyro amplifier reference over 0.3 V
thermal:
  time_constant_s: 300           # [assumption] a 250 g unit [II.B] in a neoprene shell [III.D]: minutes
  self_heating_c: 0              # [assumption] offsets are referred to the unit's own working temperature
uart_baud: 57600                 # [assumption] MCU UART to the modem (docs/radio-protocol.md: budget)
radio:
  bit_rate_bps: 38400            # [II.B] 433 MHz link; [assumption] its bit rate, not given in the paper
  modem_buffer_bytes: 256        # [assumption] modem FIFO
channels:
  # Accelerometers: 3 x mono-axial 3031 (EuroSensors) [II.A]; ±2 g part [datasheet class, PAPER_NOTES].
  # [assumption] 100 mV/g at the sensor output, so that ±2 g fills ±2 V of the ADC span after G = 10.
  # Random noise e_r = 1e-2 m/s² [II.E], read as RMS in the chain's band. Per-trial error ranges [II.E]:
  # offset 0.5e-2 m/s², sensitivity error γ 2e-4, assembly orientation error α_e 0.06 deg.
  - {name: acc_x, kind: accelerometer, axis: x, mux_input: 0, sensitivity_mv_per_g: 100, null_v: 2.5,
     amplifier_reference_v: 2.5, range_g: 2, noise_rms_m_s2: 0.05,
     offset_range_m_s2: 0.025, sensitivity_error_range: 0.001, misalignment_range_deg: 0.3,
     position_error_range_mm: 2.5, position_mm: [0, 0, 0]}
  - {name: acc_y, kind: accelerometer, axis: y, mux_input: 1, sensitivity_mv_per_g: 100, null_v: 2.5,
     amplifier_reference_v: 2.5, range_g: 2, noise_rms_m_s2: 0.05,
     offset_range_m_s2: 0.025, sensitivity_error_range: 0.001, misalignment_range_deg: 0.3,
     position_error_range_mm: 2.5, position_mm: [0, 0, 0]}
  - {name: acc_z, kind: accelerometer, axis: z, mux_input: 2, sensitivity_mv_per_g: 100, null_v: 2.5,
     amplifier_reference_v: 2.5, range_g: 2, noise_rms_m_s2: 0.05,
     offset_range_m_s2: 0.025, sensitivity_error_range: 0.001, misalignment_range_deg: 0.3,
     position_error_range_mm: 2.5, position_mm: [0, 0, 0]}
  # Rate gyroscopes: 3 x Murata ENC-03J [II.A]: 0.67 mV/(deg/s), ±300 deg/s, null 1.35 V [datasheet].
  # Random error e_r = 0.1 deg/s [II.E]. The amplifier reference is the nominal null, trimmed by the DAC.
  # Per-trial error ranges [II.E]: γ 1e-3, thermal offset error e0 5 deg/s/°C (away from 25 °C; the
  # paper's "4.5 deg/s/°C" drift and eq. 6 are the device-fidelity work), α_e 0.06 deg.
  - {name: gyro_x, kind: gyroscope, axis: x, mux_input: 3, sensitivity_mv_per_deg_s: 0.67, null_v: 1.35,
     amplifier_reference_v: 1.35, dac_channel: 0, range_deg_s: 300, noise_rms_deg_s: 0.5,
     sensitivity_error_range: 0.005, thermal_offset_range_deg_s_per_c: 25,
     thermal_drift_deg_s_per_c: 4.5, misalignment_range_deg: 0.3}
  - {name: gyro_y, kind: gyroscope, axis: y, mux_input: 4, sensitivity_mv_per_deg_s: 0.67, null_v: 1.35,
     amplifier_reference_v: 1.35, dac_channel: 1, range_deg_s: 300, noise_rms_deg_s: 0.5,
     sensitivity_error_range: 0.005, thermal_offset_range_deg_s_per_c: 25,
     thermal_drift_deg_s_per_c: 4.5, misalignment_range_deg: 0.3}
  - {name: gyro_z, kind: gyroscope, axis: z, mux_input: 5, sensitivity_mv_per_deg_s: 0.67, null_v: 1.35,
     amplifier_reference_v: 1.35, dac_channel: 2, range_deg_s: 300, noise_rms_deg_s: 0.5,
     sensitivity_error_range: 0.005, thermal_offset_range_deg_s_per_c: 25,
     thermal_drift_deg_s_per_c: 4.5, misalignment_range_deg: 0.3}
  # Thermal sensor LM335 [II.A]: 10 mV/K, 2.98 V at 25 °C [datasheet]; reference at 2.98 V so that
  # 0.5 .. 49.5 °C fills the ADC span after G = 10.
  - {name: temp, kind: thermal, mux_input: 6, sensitivity_mv_per_k: 10, null_v: 2.98, null_at_c: 25,
     amplifier_reference_v: 2.98, range_c: [-40, 100], noise_rms_k: 0,
     offset_range_k: 5}
