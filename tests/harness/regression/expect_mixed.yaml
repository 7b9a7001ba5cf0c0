# Expectations of every kind on the default rotation with a watchdog hang at 1 s: the ones that hold and
# two that must fail (tests/harness/regression/expectations_test.cpp reads the verdicts).
name: expect_mixed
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
    radio.crc_rejected: {max: 0}
    firmware_status.resets: {equals: 1}
    firmware_status.reset_cause: {equals: watchdog}
    status_stream.fault_flags_seen_names: {excludes: [stuck, rail]}
    commands.list[watchdog_test].status: {equals: ok}
    channels[gyro_z].max: {min: 180, max: 195}
    pose.angle_error.max_deg: {max: 0.01}          # fails: the nominal reconstruction is off by ~1 deg
  channels:
    - {channel: gyro_z, from_s: 0.2, to_s: 0.9, rms_error: {max: 1.0}, max: {min: 180}}
    - {channel: acc_z, from_s: 0.2, to_s: 0.9, mean: {min: 9.7, max: 9.9}}
  events:
    - {reset: watchdog, from_s: 1.0, to_s: 1.2}
    - {reset: software, from_s: 0, to_s: 2.5}      # fails: no software reset
