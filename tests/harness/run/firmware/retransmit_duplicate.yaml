# Retransmissions of commands that were executed (docs/radio-protocol.md, "Retransmission"): a timeout
# shorter than an acknowledgement takes to reach the PC (it is delivered one quantum later) makes the PC
# send each command twice; the firmware must answer the second copy without executing it again, so the
# reset resets once and the watchdog self-test hangs once.
name: retransmit_duplicate
duration_s: 4
seed: 1
motion:
  kind: rotation
  axis: z
  amplitude_deg: 60
  frequency_hz: 1
device:
  profile: paper
downlink:
  ack_timeout_s: 0.05
  retries: 1
commands:
  - {at_s: 1.0, command: reset}
  - {at_s: 2.0, command: watchdog_test}
