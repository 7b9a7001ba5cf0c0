# The downlink in closed loop (docs/testing.md): commands accepted, refused and rejected, and malformed
# packets that the firmware must skip and count (a bad CRC, an unknown type, a header of version 2).
name: commands
duration_s: 4
seed: 1
motion:
  kind: rotation
  axis: z
  amplitude_deg: 60
  frequency_hz: 1
device:
  profile: paper
firmware:
  battery_v: 3.7
commands:
  - {at_s: 0.5, command: stop}
  - {at_s: 0.6, command: set_rate, value: 100}               # while stopped: accepted
  - {at_s: 0.8, command: start}
  - {at_s: 1.0, command: set_rate, value: 200}               # while transmitting: refused
  - {at_s: 1.2, command: read_nvm, offset: 0, length: 8}
  - {at_s: 1.4, command: set_scan_period_us, value: 500}     # below 1000 us: bad argument
  # "start" with sequence 0x7777 and its CRC's last byte changed: no acknowledgement, a CRC reject.
  - {at_s: 1.6, command: raw, bytes: [0x14, 0x6F, 0x18, 0x00, 0x77, 0x77, 0x00, 0x00]}
  # A CRC-good packet of type 7 (no such command), sequence 0x7777: acknowledged as unknown.
  - {at_s: 1.8, command: raw, bytes: [0x14, 0x6F, 0x17, 0x00, 0x77, 0x77, 0xF4, 0x51]}
  # Garbage, then a sync whose header says version 2: skipped, a header reject.
  - {at_s: 2.0, command: raw, bytes: [0x00, 0x14, 0x14, 0x6F, 0x28, 0x00, 0x01, 0x00, 0x00, 0x00]}
  - {at_s: 2.2, command: write_nvm, offset: 105, data: [0]}  # a reserved byte, rewritten with its value
  - {at_s: 2.4, command: stop}
