# An overloaded link (docs/radio-protocol.md, "Bit-rate budget"): 400 Hz scans make 5759 B/s, which the
# UART carries and the 38400 bit/s air does not; the modem drops bytes. Every packet the firmware sent must
# be received or counted lost, those lost after the last one received included.
name: overload
duration_s: 3
seed: 1
motion:
  kind: rotation
  axis: z
  amplitude_deg: 60
  frequency_hz: 1
device:
  profile: paper
commands:
  - {at_s: 0.5, command: stop}
  - {at_s: 0.6, command: set_rate, value: 400}
  - {at_s: 0.8, command: start}
