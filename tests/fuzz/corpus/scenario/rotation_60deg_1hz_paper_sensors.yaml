# scenarios/rotation_60deg_1hz.yaml on the paper's own simulation model (profile paper_sensors: the II.E sensor errors
# on ideal electronics), for the campaigns of Tables I and II (docs/reproduction.md).
name: rotation_60deg_1hz_paper_sensors
duration_s: 4.0
seed: 1
motion:
  kind: rotation
  axis: z
  shape: one_minus_cos
  amplitude_deg: 60
  frequency_hz: 1
  periods: 0            # 0: repeat until the end of the run
environment:
  temperature_c: 25
device:
  profile: paper_sensors
