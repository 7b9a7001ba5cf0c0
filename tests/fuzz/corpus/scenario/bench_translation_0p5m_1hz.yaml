# The paper's bench (Table III): 0.5 m at 1 Hz along the device's x axis, 0 -> 0.5 -> 0 m repeated over
# 4 s, on the linear carriage of the rig: the truth is the servo's achieved motion.
name: bench_translation_0p5m_1hz
duration_s: 4.0
seed: 1
motion:
  kind: translation
  axis: x
  shape: one_minus_cos
  amplitude_m: 0.5
  frequency_hz: 1
  periods: 0
rig:
  servo: on              # linear axis, 30 mm pulley, carriage and unit 1 kg (docs/motion-rig.md)
environment:
  temperature_c: 25
device:
  profile: paper
  board_layout: board_4x5cm
output:
  vicon: {trigger_offset_ms: 0}
