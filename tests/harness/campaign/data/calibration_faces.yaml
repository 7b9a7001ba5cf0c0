# The six faces of scenarios/calibration_static_faces.yaml on the unit of scenarios/rotation_60deg_1hz.yaml
# (profile paper, no board layout), for the calibrated-campaign test.
name: calibration_faces
duration_s: 46.0         # 6 faces x 6 s + 5 turns x 2 s
seed: 1
motion:
  kind: calibration_faces
  dwell_s: 6
  turn_s: 2
device:
  profile: paper
