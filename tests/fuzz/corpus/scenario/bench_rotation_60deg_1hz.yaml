# The paper's bench (Table III): 60 deg at 1 Hz about the device's z axis, 0 -> 60 -> 0 deg repeated over
# 4 s, on the DMC-1410 rotary table: the truth is the servo's achieved motion, the law only its input.
# The sensors sit on the 4 x 5 cm board (their own lever arms); the virtual VICON records the reference.
name: bench_rotation_60deg_1hz
duration_s: 4.0
seed: 1
motion:
  kind: rotation
  axis: z
  shape: one_minus_cos
  amplitude_deg: 60
  frequency_hz: 1
  periods: 0
rig:
  servo: on              # rotary table, 20:1, payload 1e-3 kg m^2 (docs/motion-rig.md: servo model)
environment:
  temperature_c: 25
device:
  profile: paper
  board_layout: board_4x5cm
output:
  vicon: {trigger_offset_ms: 0}
