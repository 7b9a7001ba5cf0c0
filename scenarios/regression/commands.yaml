# Regression: the downlink's command handling. Accepted, refused (a rate change while transmitting) and
# rejected (a scan period below 1000 us) commands, and malformed packets the firmware must skip and
# count: a bad CRC (no acknowledgement), an unknown type (acknowledged as unknown), a header of version 2.
name: reg_commands
duration_s: 3
seed: 1
motion:
  kind: static
device:
  profile: paper
commands:
  - {at_s: 0.3, command: set_rate, value: 200}               # while transmitting: refused
  - {at_s: 0.5, command: set_scan_period_us, value: 500}     # below 1000 us: bad argument
  # "start" with sequence 0x7777 and its CRC replaced by 00 00 (the right one is 1A 85): no
  # acknowledgement, a CRC reject.
  - {at_s: 0.7, command: raw, bytes: [0x14, 0x6F, 0x18, 0x00, 0x77, 0x77, 0x00, 0x00]}
  # A CRC-good packet of type 7 (no such command), sequence 0x7777: acknowledged as unknown.
  - {at_s: 0.9, command: raw, bytes: [0x14, 0x6F, 0x17, 0x00, 0x77, 0x77, 0xF4, 0x51]}
  # Garbage, then a sync whose header says version 2: skipped, a header reject.
  - {at_s: 1.1, command: raw, bytes: [0x00, 0x14, 0x14, 0x6F, 0x28, 0x00, 0x01, 0x00, 0x00, 0x00]}
  - {at_s: 1.3, command: stop}
  - {at_s: 1.6, command: start}
expect:
  summary:
    commands.list[0].status: {equals: refused}
    commands.list[1].status: {equals: bad_argument}
    commands.list[stop].status: {equals: ok}
    commands.list[start].status: {equals: ok}
    commands.unanswered: {equals: 0}
    commands.acks_unmatched: {equals: 1}        # the unknown type's acknowledgement
    commands.raw_packets_sent: {equals: 3}
    firmware_status.commands_rejected: {min: 3}
    radio.sequence_gaps: {equals: 0}
