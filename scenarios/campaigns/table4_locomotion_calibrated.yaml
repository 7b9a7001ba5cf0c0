# Table IV of the paper (section III.D) on calibrated units, as the paper's clinical unit was (II.D): each
# trial's unit is calibrated through the loop first (the six faces, 6 s each, and the constant rates with
# 1.5-s plateaus), then runs its locomotion task with its nvm.bin and calibration.json, compared in the
# sagittal plane against the virtual VICON. The displacement candidates of docs/reproduction.md are
# reported beside our figure. docs/campaigns.md, "Calibrated trials".
name: table4_locomotion_calibrated
title: "Table IV: locomotion tasks, calibrated units, 4 s, 25 trials each (pitch, displacement)"
seed: 2005
trials: 25
error_statistic: max
displacement_candidates: true
rows:
  - name: sit_to_stand
    scenario: ../locomotion_sit_to_stand.yaml
    angle_error: pitch
    calibrate: {faces: ../calibration_static_faces_origin.yaml, rates: ../calibration_quick_constant_rates_origin.yaml}
    paper: {me_angle_deg: 1.3, max_angle_deg: 1.8, sd_angle_deg: 0.4,
            me_displacement_m: 27.0e-3, max_displacement_m: 32.0e-3, sd_displacement_m: 4.0e-3}
  - name: gait_initiation
    scenario: ../locomotion_gait_initiation.yaml
    angle_error: pitch
    calibrate: {faces: ../calibration_static_faces_origin.yaml, rates: ../calibration_quick_constant_rates_origin.yaml}
    paper: {me_angle_deg: 0.8, max_angle_deg: 1.3, sd_angle_deg: 0.3,
            me_displacement_m: 22.0e-3, max_displacement_m: 27.0e-3, sd_displacement_m: 3.0e-3}
  - name: stand_to_sit
    scenario: ../locomotion_stand_to_sit.yaml
    angle_error: pitch
    calibrate: {faces: ../calibration_static_faces_origin.yaml, rates: ../calibration_quick_constant_rates_origin.yaml}
    paper: {me_angle_deg: 1.2, max_angle_deg: 1.7, sd_angle_deg: 0.3,
            me_displacement_m: 26.0e-3, max_displacement_m: 31.0e-3, sd_displacement_m: 4.0e-3}
