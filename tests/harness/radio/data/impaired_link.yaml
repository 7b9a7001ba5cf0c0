# Every impairment of the radio channel on, in both directions, with commands on the downlink: the
# channel's accounting must stay exact (tests/harness/radio/radio_run_test.cpp).
name: impaired_link
duration_s: 6.0
seed: 7
motion:
  kind: rotation
  axis: z
  shape: one_minus_cos
  amplitude_deg: 60
  frequency_hz: 1
  periods: 0
environment:
  temperature_c: 25
device:
  profile: paper
commands:
  - {at_s: 0.5, command: stop}
  - {at_s: 0.6, command: set_rate, value: 100}
  - {at_s: 0.8, command: start}
  - {at_s: 1.2, command: read_nvm, offset: 0, length: 8}
  - {at_s: 2.2, command: read_nvm, offset: 8, length: 8}
  - {at_s: 3.1, command: read_nvm, offset: 16, length: 8}
  - {at_s: 4.4, command: read_nvm, offset: 24, length: 8}
radio:
  uplink:
    bit_error_rate: 2.0e-5
    gilbert_elliott: {p_good_to_bad: 2.0e-5, p_bad_to_good: 0.05, ber_good: 0, ber_bad: 0.2}
    fades:
      - {start_s: 1.5, end_s: 1.61}
      - {start_s: 3.0, end_s: 3.013}
    false_bytes_per_s: 20
    latency_ms: 4
    jitter_ms: 3
  downlink:
    bit_error_rate: 1.0e-4
    gilbert_elliott: {p_good_to_bad: 1.0e-5, p_bad_to_good: 0.1, ber_good: 0, ber_bad: 0.1}
    fades:
      - {start_s: 2.2, end_s: 2.21}
    false_bytes_per_s: 5
    latency_ms: 2
    jitter_ms: 1
