# Regression: the watchdog. The self-test command at 1 s hangs the main loop on purpose; the host HAL's
# virtual-time watchdog must reset the MCU 100 ms after the last kick, and the status packets after the
# reboot must report the cause and the count, with the sequence continued.
name: reg_watchdog
duration_s: 2.5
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
expect:
  summary:
    firmware_status.resets: {equals: 1}
    firmware_status.reset_cause: {equals: watchdog}
    status_stream.reboots[0].reset_cause: {equals: watchdog}
    commands.list[watchdog_test].status: {equals: ok}
  events:
    - {reset: watchdog, from_s: 1.0, to_s: 1.15}
    - {fault_flag: watchdog_reset, after_s: 1.0, within_ms: 1500}
