# Clinical validation (paper II.D, Table IV): stand-to-sit as an L5 trunk trajectory in the sagittal plane
# (pitch, antero-posterior and vertical displacement), after 1 s standing still, compared over 4 s. The
# subject's parameters are drawn from the seed (docs/motion-rig.md: locomotion tasks); VICON records the
# reference. The unit is mounted with device x forward and z up when the trunk is upright.
name: locomotion_stand_to_sit
duration_s: 4.0
seed: 1
motion:
  kind: locomotion
  task: stand_to_sit
  subject: 0
  variability: true
  start_time_s: 1.0
device:
  profile: paper
output:
  vicon: {trigger_offset_ms: 0}
