# The default scenario: the paper's maximal bench rotation (Table III), 60 deg at 1 Hz about the device's
# z axis, as rest-to-rest periods 0 -> 60 -> 0 deg repeated through a 4-s interval (docs/scenarios.md).
name: rotation_60deg_1hz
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
  profile: paper
