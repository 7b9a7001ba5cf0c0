# A command lost and retransmitted (docs/radio-protocol.md, "Retransmission"): the watchdog self-test
# hangs the main loop at 1.0 s, so the `stop` at 1.05 s waits unread in the UART's receive FIFO and dies
# with it at the watchdog reset (1.1 s); no acknowledgement comes, and the PC sends it again.
name: retransmit_lost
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
  ack_timeout_s: 0.5
  retries: 2
commands:
  - {at_s: 1.0, command: watchdog_test}
  - {at_s: 1.05, command: stop}
