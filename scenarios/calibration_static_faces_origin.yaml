# scenarios/calibration_static_faces.yaml for a unit whose sensors sit at the device origin (no board_layout), as the
# locomotion scenarios' unit: what the calibrated Table IV calibrates (campaigns/table4_locomotion_calibrated.yaml).
# Accelerometer calibration (paper II.D): each of the six faces on a horizontal plane, held still for
# 6 s, with 2-s turns between faces (docs/motion-rig.md: calibration motions).
name: calibration_static_faces_origin
duration_s: 46.0         # 6 faces x 6 s + 5 turns x 2 s
seed: 1
motion:
  kind: calibration_faces
  dwell_s: 6
  turn_s: 2
device:
  profile: paper
