# Table IV of the paper (section III.D): the clinical validation, 25 trials of each locomotion task over
# 4 s, compared in the sagittal plane (pitch and displacement) against the virtual VICON's reconstructed
# pose (the scenarios turn output.vicon on). Each trial draws its own subject from its seed.
name: table4_locomotion
title: "Table IV: locomotion tasks, 4 s, 25 trials each (pitch, displacement)"
seed: 2005
trials: 25
error_statistic: max
rows:
  - name: sit_to_stand
    scenario: ../locomotion_sit_to_stand.yaml
    angle_error: pitch
    paper: {me_angle_deg: 1.3, max_angle_deg: 1.8, sd_angle_deg: 0.4,
            me_displacement_m: 27.0e-3, max_displacement_m: 32.0e-3, sd_displacement_m: 4.0e-3}
  - name: gait_initiation
    scenario: ../locomotion_gait_initiation.yaml
    angle_error: pitch
    paper: {me_angle_deg: 0.8, max_angle_deg: 1.3, sd_angle_deg: 0.3,
            me_displacement_m: 22.0e-3, max_displacement_m: 27.0e-3, sd_displacement_m: 3.0e-3}
  - name: stand_to_sit
    scenario: ../locomotion_stand_to_sit.yaml
    angle_error: pitch
    paper: {me_angle_deg: 1.2, max_angle_deg: 1.7, sd_angle_deg: 0.3,
            me_displacement_m: 26.0e-3, max_displacement_m: 31.0e-3, sd_displacement_m: 4.0e-3}
