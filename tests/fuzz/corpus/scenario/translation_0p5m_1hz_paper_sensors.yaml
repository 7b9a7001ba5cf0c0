# scenarios/translation_0p5m_1hz.yaml on the paper's own simulation model (profile paper_sensors: the II.E sensor errors
# on ideal electronics), for the campaigns of Tables I and II (docs/reproduction.md).
name: translation_0p5m_1hz_paper_sensors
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
  profile: paper_sensors
