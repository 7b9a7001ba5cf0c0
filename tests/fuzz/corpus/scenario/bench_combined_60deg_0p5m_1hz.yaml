# A combination on the bench: 60 deg about the device's z axis on the rotary table, riding on the linear
# carriage that moves 0.5 m along the device's x axis, both 0 -> A -> 0 at 1 Hz, repeated over 4 s; the
# truth is the two servo axes' achieved motion.
name: bench_combined_60deg_0p5m_1hz
duration_s: 4.0
seed: 1
motion:
  kind: combined
  axis: z                # the rotation's device axis
  amplitude_deg: 60
  translation_axis: x    # the translation's device axis (its world direction at the start)
  amplitude_m: 0.5
  shape: one_minus_cos
  frequency_hz: 1
  periods: 0
rig:
  servo: on
environment:
  temperature_c: 25
device:
  profile: paper
  board_layout: board_4x5cm
output:
  vicon: {trigger_offset_ms: 0}
