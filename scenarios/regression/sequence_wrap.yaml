# Regression: the 16-bit sequence number's wrap. At 1 kHz scans on a fast link (250 sample packets/s)
# 280 s of device time send more than 65536 packets: the decoder must see no gap or duplicate across the
# wrap and the status packets' end-to-end CRC must hold on both sides of it.
name: reg_sequence_wrap
duration_s: 280
seed: 1
motion:
  kind: static
device:
  profile: ../../tests/harness/run/firmware/fast_link_test.yaml
commands:
  - {at_s: 0.1, command: stop}
  - {at_s: 0.2, command: set_scan_period_us, value: 1000}
  - {at_s: 0.3, command: start}
expect:
  summary:
    radio.packets_sent: {min: 65537}
    radio.sequence_gaps: {equals: 0}
    radio.duplicates: {equals: 0}
    radio.crc_rejected: {equals: 0}
    radio.end_to_end.intervals_failed: {equals: 0}
    radio.end_to_end.intervals_checked: {min: 270}
    firmware_status.scan_period_us: {equals: 1000}
