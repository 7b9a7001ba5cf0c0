# Accelerometer calibration (paper II.D): each of the six faces on a horizontal plane, held still for
# 6 s, with 2-s turns between faces (docs/motion-rig.md: calibration motions).
name: calibration_static_faces
duration_s: 46.0         # 6 faces x 6 s + 5 turns x 2 s
seed: 1
motion:
  kind: calibration_faces
  dwell_s: 6
  turn_s: 2
device:
  profile: paper
  board_layout: board_4x5cm
