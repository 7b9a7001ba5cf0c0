name: static_level
duration_s: 2.0
seed: 1
motion:
  kind: static
environment:
  temperature_c: 25
device:
  profile: paper
faults:
  - {kind: sensor_stuck_at, target: gyro_y, start_s: 0.5, duration_s: 0.2, value: 1.5}
  - {kind: sensor_noise_burst, target: acc_x, start_s: 0.3, duration_s: 0.1, period_s: 0.05, duty: 0.5, value: 0.2}
  - {kind: sensor_offset_drift, target: gyro_z, start_s: 0.2, rate_per_s: 0.01}
  - {kind: amplifier_short_to_supply, target: acc_z, start_s: 0.6}
  - {kind: filter_cutoff_shift, target: gyro_x, start_s: 0.1, value: 1.5}
  - {kind: adc_sar_bit_stuck_1, target: adc, start_s: 0.4, bit: 7}
  - {kind: thermal_offset, target: temp, start_s: 0.1, value: 3}
  - {kind: brown_out, target: mcu, start_s: 0.7, duration_s: 0.01}
  - {kind: ram_bit_flip, target: firmware.bss, start_s: 0.2, offset: random, bit: 0}
  - {kind: nvm_byte_write, target: nvm, start_s: 0.2, offset: 4, value: 17}
  - {kind: radio_burst_errors, target: uplink, start_s: 0.1, duration_s: 0.3, parameters: [0.001, 0.1, 0.5]}
  - {kind: node_hang, target: rig, start_s: 0.9}
