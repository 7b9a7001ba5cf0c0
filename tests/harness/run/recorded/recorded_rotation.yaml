# A recorded motion (docs/motion-rig.md: recorded motions): the 60 deg 1 Hz rotation about z, measured at
# 100 Hz, played through the rig; the decoded gyro_z must follow it.
name: recorded_rotation
duration_s: 2.5
seed: 1
motion:
  kind: recorded
  file: rotation_60deg_1hz.csv
  smoothing_hz: 10
device:
  profile: paper
