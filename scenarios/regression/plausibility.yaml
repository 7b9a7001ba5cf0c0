# Regression: the plausibility checks. The ideal device (no noise) lying still gives the same code on
# every accelerometer and gyro scan after scan; after 200 scans (1 s at 200 Hz) the stuck check must flag
# them, seen in the next status packet, while nothing else is flagged.
name: reg_plausibility
duration_s: 2.5
seed: 1
motion:
  kind: static
device:
  profile: ideal
expect:
  summary:
    status_stream.fault_flags_seen_names: {includes: [plausibility, stuck, channel_gyro_z, channel_acc_x], excludes: [rail, out_of_range, channel_temp]}
  events:
    - {fault_flag: stuck, after_s: 0.99, within_ms: 1100}
