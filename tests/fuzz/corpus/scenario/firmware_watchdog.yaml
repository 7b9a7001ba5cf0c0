# A firmware hang in closed loop (docs/testing.md): the watchdog self-test command at 1 s makes the main
# loop spin without draining scans or kicking; the host HAL's virtual-time watchdog must reset the MCU
# 100 ms after the last kick, and the status packets after the reboot must say so.
name: watchdog
duration_s: 4
seed: 1
motion:
  kind: rotation
  axis: z
  amplitude_deg: 60
  frequency_hz: 1
device:
  profile: paper
commands:
  - {at_s: 1.0, command: watchdog_test}
  - {at_s: 2.5, command: reset}
