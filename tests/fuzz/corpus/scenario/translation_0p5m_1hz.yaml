# The paper's maximal bench translation (Table III): 0.5 m at 1 Hz along the device's x axis, as
# rest-to-rest periods 0 -> 0.5 -> 0 m repeated through a 4-s interval.
name: translation_0p5m_1hz
duration_s: 4.0
seed: 1
motion:
  kind: translation
  axis: x
  shape: one_minus_cos
  amplitude_m: 0.5
  frequency_hz: 1
  periods: 0
environment:
  temperature_c: 25
device:
  profile: paper
