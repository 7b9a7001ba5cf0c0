# Regression: rate changes. The PC stops the sampling, sets 100 Hz and starts again: the firmware
# accepts it while stopped and then scans every 10 ms: a status interval (1 s) then carries 25 sample
# packets of 4 scans instead of 50.
name: reg_rate_change
duration_s: 3
seed: 1
motion:
  kind: static
device:
  profile: paper
commands:
  - {at_s: 0.2, command: stop}
  - {at_s: 0.3, command: set_rate, value: 100}
  - {at_s: 0.4, command: start}
expect:
  summary:
    commands.list[set_rate].status: {equals: ok}
    firmware_status.scan_period_us: {equals: 10000}
    radio.sequence_gaps: {equals: 0}
    firmware_status.sample_packets_in_interval: {equals: 25}
