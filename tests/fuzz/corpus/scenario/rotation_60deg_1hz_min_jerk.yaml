# The default rotation with a minimum-jerk shape (zero acceleration at rest): 60 deg at 1 Hz about z.
name: rotation_60deg_1hz_min_jerk
duration_s: 4.0
seed: 1
motion:
  kind: rotation
  axis: z
  shape: minimum_jerk
  amplitude_deg: 60
  frequency_hz: 1
  periods: 0
environment:
  temperature_c: 25
device:
  profile: paper
