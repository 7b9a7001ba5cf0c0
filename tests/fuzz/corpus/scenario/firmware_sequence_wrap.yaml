# The sequence-number wrap in closed loop (docs/testing.md): the PC stops the sampling, sets 1 kHz scans
# and starts again; with 4 scans per packet that is 250 sample packets/s (plus one status packet/s) on a
# test profile whose link is fast enough for it, so 540 s of device time send 135,000+ packets and the
# 16-bit sequence number wraps twice.
name: sequence_wrap
duration_s: 540
seed: 1
motion:
  kind: rotation
  axis: z
  amplitude_deg: 60
  frequency_hz: 1
device:
  profile: fast_link_test.yaml
commands:
  - {at_s: 0.1, command: stop}
  - {at_s: 0.2, command: set_scan_period_us, value: 1000}
  - {at_s: 0.3, command: start}
