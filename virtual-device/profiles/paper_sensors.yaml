# The paper's simulation model (section II.E) and nothing else: the "paper" profile's sensors, with every
# error source of II.E drawn per trial, on ideal electronics (no amplifier offset or gain error, nominal
# filter parts, an ideal converter). The paper's model per channel is output = (1 + γ)·input + offset +
# noise (PAPER_NOTES.md); the electronics' tolerances of the "paper" profile are our assumptions, not the
# paper's, so this profile isolates what the paper simulated (docs/reproduction.md).
# Derived from the profile "paper": the same numbers, sources and assumptions otherwise.
name: paper_sensors
supply_v: 5.0                    # [assumption] single 5 V supply for sensors, op-amps and the MCU
analog_step_ns: 100000           # [assumption] 10 kHz internal step of the analog chains (>= 10 kHz)
amplifier:
  gain: 10                       # [II.B] "seven amplifiers (G = 10)"
  output_mid_v: 2.5              # [assumption] output reference at half the ADC span
  rail_low_v: 0.05               # [assumption] rail-to-rail output op-amp on 5 V
  rail_high_v: 4.95
  offset_range_mv: 0              # [assumption] input-referred offset of a precision op-amp, per trial
  gain_error_range: 0             # [assumption] G set by 0.1 % resistors, per trial
filter:
  cutoff_hz: 14                  # [II.B] "Butterworth Low Pass Filter response at a cutoff frequency of 14 Hz"
  q: 0.7071067811865476          # [II.B] second-order Butterworth (Sallen-Key VCVS cell): Q = 1/sqrt(2)
  resistor_tolerance: 0          # [assumption] 1 % resistors and 5 % capacitors move fc and Q per trial
  capacitor_tolerance: 0   
adc:
  bits: 12                       # [II.B] "a microcontroller that features a 12 b A/D converter"
  reference_v: 5.0               # [assumption] ratiometric to the supply
  clock_hz: 1.0e6                # [assumption] SAR clock; 14 cycles per channel (docs/adc.md)
  # [assumption] datasheet class of a 12-bit MCU ADC of the period, drawn per trial; the reference is the
  # supply, as the sensors' (ratiometric): no reference error in the paper profile.
  offset_range_lsb: 0
  gain_error_range: 0
  reference_error_range: 0
  inl_bow_range_lsb: 0
  dnl_rms_lsb: 0
  aperture_delay_ns: 0
  aperture_jitter_rms_ns: 0
dac:
  reference_v: 5.0               # [II.B] "an 8 b D/A converter"; [assumption] its use: gyro reference trim
  trim_span_v: 0.3               # [assumption] 256 codes move the gyro amplifier reference over 0.3 V
thermal:
  time_constant_s: 0             # [II.E] the simulation's temperature variation acts at the sensor: no lag
  self_heating_c: 0              # [assumption] offsets are referred to the unit's own working temperature
uart_baud: 57600                 # [assumption] MCU UART to the modem (docs/radio-protocol.md: budget)
radio:
  bit_rate_bps: 38400            # [II.B] 433 MHz link; [assumption] its bit rate, not given in the paper
  modem_buffer_bytes: 256        # [assumption] modem FIFO
channels:
  # Accelerometers: 3 x mono-axial 3031 (EuroSensors) [II.A]; ±2 g part [datasheet class, PAPER_NOTES].
  # [assumption] 100 mV/g at the sensor output, so that ±2 g fills ±2 V of the ADC span after G = 10.
  # Random noise e_r = 1e-2 m/s² [II.E], read as RMS in the chain's band. Per-trial error ranges [II.E]:
  # offset 0.5e-2 m/s², sensitivity error γ 2e-4, assembly orientation error α_e 0.06 deg, assembly
  # position error p_e 0.5 mm [II.E]. Nominal positions at the device origin [assumption: the board
  # layout of Fig. 3 gives no coordinates; the origin is the accelerometer tern]. Crosstalk absent [III.A].
  - {name: acc_x, kind: accelerometer, axis: x, mux_input: 0, sensitivity_mv_per_g: 100, null_v: 2.5,
     amplifier_reference_v: 2.5, range_g: 2, noise_rms_m_s2: 1.0e-2,
     offset_range_m_s2: 0.5e-2, sensitivity_error_range: 2.0e-4, misalignment_range_deg: 0.06,
     position_error_range_mm: 0.5, position_mm: [0, 0, 0]}
  - {name: acc_y, kind: accelerometer, axis: y, mux_input: 1, sensitivity_mv_per_g: 100, null_v: 2.5,
     amplifier_reference_v: 2.5, range_g: 2, noise_rms_m_s2: 1.0e-2,
     offset_range_m_s2: 0.5e-2, sensitivity_error_range: 2.0e-4, misalignment_range_deg: 0.06,
     position_error_range_mm: 0.5, position_mm: [0, 0, 0]}
  - {name: acc_z, kind: accelerometer, axis: z, mux_input: 2, sensitivity_mv_per_g: 100, null_v: 2.5,
     amplifier_reference_v: 2.5, range_g: 2, noise_rms_m_s2: 1.0e-2,
     offset_range_m_s2: 0.5e-2, sensitivity_error_range: 2.0e-4, misalignment_range_deg: 0.06,
     position_error_range_mm: 0.5, position_mm: [0, 0, 0]}
  # Rate gyroscopes: 3 x Murata ENC-03J [II.A]: 0.67 mV/(deg/s), ±300 deg/s, null 1.35 V [datasheet].
  # Random error e_r = 0.1 deg/s [II.E]. The amplifier reference is the nominal null, trimmed by the DAC.
  # Per-trial error ranges [II.E]: γ 1e-3, thermal offset error e0 5 deg/s/°C, α_e 0.06 deg; nominal
  # thermal drift of the null 4.5 deg/s/°C [II.E: "5 mV/°C corresponding to 4.5 deg/s/°C"], both away
  # from 25 °C (the drift law of eq. 6 is not modelled yet).
  - {name: gyro_x, kind: gyroscope, axis: x, mux_input: 3, sensitivity_mv_per_deg_s: 0.67, null_v: 1.35,
     amplifier_reference_v: 1.35, dac_channel: 0, range_deg_s: 300, noise_rms_deg_s: 0.1,
     sensitivity_error_range: 1.0e-3, thermal_offset_range_deg_s_per_c: 5,
     thermal_drift_deg_s_per_c: 4.5, misalignment_range_deg: 0.06}
  - {name: gyro_y, kind: gyroscope, axis: y, mux_input: 4, sensitivity_mv_per_deg_s: 0.67, null_v: 1.35,
     amplifier_reference_v: 1.35, dac_channel: 1, range_deg_s: 300, noise_rms_deg_s: 0.1,
     sensitivity_error_range: 1.0e-3, thermal_offset_range_deg_s_per_c: 5,
     thermal_drift_deg_s_per_c: 4.5, misalignment_range_deg: 0.06}
  - {name: gyro_z, kind: gyroscope, axis: z, mux_input: 5, sensitivity_mv_per_deg_s: 0.67, null_v: 1.35,
     amplifier_reference_v: 1.35, dac_channel: 2, range_deg_s: 300, noise_rms_deg_s: 0.1,
     sensitivity_error_range: 1.0e-3, thermal_offset_range_deg_s_per_c: 5,
     thermal_drift_deg_s_per_c: 4.5, misalignment_range_deg: 0.06}
  # Thermal sensor LM335 [II.A]: 10 mV/K, 2.98 V at 25 °C [datasheet]; reference at 2.98 V so that
  # 0.5 .. 49.5 °C fills the ADC span after G = 10. No error of its own: II.E lists none for the thermal
  # sensor (the paper profile has the datasheet's ±1 °C).
  - {name: temp, kind: thermal, mux_input: 6, sensitivity_mv_per_k: 10, null_v: 2.98, null_at_c: 25,
     amplifier_reference_v: 2.98, range_c: [-40, 100], noise_rms_k: 0,
     offset_range_k: 0}
