# Every fault kind of docs/fault-injection.md on the paper's device (the 60°, 1-Hz rotation of Table II),
# 1,000 trials of 4 s on 10 seeds: each trial draws a kind by weight, then its target, start time, duration
# and parameters; each is classified against its seed's golden twin. Over ipc: the firmware in its own
# executable, as a user runs it (inproc gives the same result lines, its node crashes run over ipc). Ranges: a sensor's parameters span its input range (gyro ±5.2 rad/s ≈ ±300 deg/s,
# accelerometer ±2 g); the times fall anywhere in the run after the firmware's first status packet.
name: faults_all_kinds
title: "Every fault kind on the paper's device, 4 s, 1000 trials"
seed: 2016
trials: 1000
duration_s: 4.0
transport: ipc
node_timeout_s: 2     # a hung node is named after 2 s of wall time (a 4-s trial's quantum takes milliseconds)
rows:
  - name: rotation
    scenario: ../rotation_60deg_1hz_battery.yaml   # the default scenario with the battery measured (battery_sag)
faults:
  seeds: 10
  draw:
    # sensor
    - kind: sensor_stuck_at
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
      value: {uniform: [-2.0, 2.0]}
    - kind: sensor_stuck_last
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
    - kind: sensor_offset_step
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
      value: {uniform: [-0.5, 0.5]}
    - kind: sensor_offset_drift
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
      rate_per_s: {uniform: [-0.2, 0.2]}
    - kind: sensor_gain_change
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
      value: {log_uniform: [0.5, 2.0]}
    - kind: sensor_noise_burst
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
      duration_s: {log_uniform: [0.05, 0.5]}
      value: {log_uniform: [0.01, 1.0]}
    - kind: sensor_disconnected
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
    # analog chain
    - kind: amplifier_short_to_ground
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
    - kind: amplifier_short_to_supply
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
    - kind: amplifier_open_input
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
    - kind: filter_cutoff_shift
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
      value: {log_uniform: [0.5, 4.0]}
    - kind: amplifier_offset_step
      target: [acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z]
      start_s: {uniform: [0.2, 3.5]}
      value: {uniform: [-0.01, 0.01]}
    # ADC, in the RTL
    - kind: adc_sar_bit_stuck_0
      weight: 2
      target: adc
      bit: {range: [0, 11]}
      start_s: {uniform: [0.2, 3.5]}
    - kind: adc_sar_bit_stuck_1
      weight: 2
      target: adc
      bit: {range: [0, 11]}
      start_s: {uniform: [0.2, 3.5]}
    - kind: adc_comparator_offset
      target: adc
      start_s: {uniform: [0.2, 3.5]}
      value: {uniform: [-0.005, 0.005]}
    - kind: adc_reference_drop
      target: adc
      start_s: {uniform: [0.2, 3.5]}
      value: {log_uniform: [0.01, 0.3]}
    - kind: adc_no_end_of_conversion
      target: adc
      start_s: {uniform: [0.2, 3.5]}
      duration_s: {log_uniform: [0.01, 0.5]}
    # thermal sensor
    - kind: thermal_stuck
      target: temp
      start_s: {uniform: [0.2, 3.5]}
    - kind: thermal_open
      target: temp
      start_s: {uniform: [0.2, 3.5]}
    - kind: thermal_offset
      target: temp
      start_s: {uniform: [0.2, 3.5]}
      value: {uniform: [-10, 10]}
    # power and clock
    - kind: brown_out
      target: mcu
      start_s: {uniform: [0.2, 3.5]}
      duration_s: {log_uniform: [0.001, 0.05]}
    - kind: battery_sag
      target: mcu
      start_s: {uniform: [0.2, 3.5]}
      value: {uniform: [0.1, 1.0]}
    - kind: oscillator_drift
      target: mcu
      start_s: {uniform: [0.2, 3.5]}
      value: {uniform: [-5000, 5000]}
    # memory
    - kind: ram_bit_flip
      weight: 2
      target: [scan_ring, pending_scans]
      start_s: {uniform: [0.2, 3.5]}
      offset: random
      bit: {range: [0, 7]}
    - kind: nvm_bit_flip
      target: nvm
      start_s: {uniform: [0.2, 3.5]}
      offset: {range: [0, 367]}
      bit: {range: [0, 7]}
    - kind: nvm_byte_write
      target: nvm
      start_s: {uniform: [0.2, 3.5]}
      offset: {range: [0, 367]}
      value: {range: [0, 255]}
    - kind: nvm_page_erase
      target: nvm
      start_s: {uniform: [0.2, 3.5]}
    # radio
    - kind: radio_bit_errors
      target: [uplink, downlink]
      start_s: {uniform: [0.2, 3.5]}
      duration_s: {log_uniform: [0.02, 0.5]}
      value: {log_uniform: [1.0e-4, 1.0e-2]}
    - kind: radio_burst_errors
      target: [uplink, downlink]
      start_s: {uniform: [0.2, 3.5]}
      duration_s: {log_uniform: [0.02, 0.5]}
      parameters: [[0.01, 0.3, 0.05], [0.05, 0.2, 0.1]]   # p_good_to_bad, p_bad_to_good, ber_bad
    - kind: radio_fade
      target: [uplink, downlink]
      start_s: {uniform: [0.2, 3.5]}
      duration_s: {log_uniform: [0.01, 0.5]}
    # nodes
    - kind: node_crash
      weight: 0.5
      target: [rig, device, firmware]
      start_s: {uniform: [0.2, 3.5]}
    - kind: node_hang
      weight: 0.5
      target: [rig, device, firmware]
      start_s: {uniform: [0.2, 3.5]}
pass:
  - {kinds: sensor_stuck_at, sdc_at_most: 0}
  - {kinds: "adc_sar_bit_stuck_*", coverage_at_least: 0.9}
