# Table III of the paper (section III.C) on calibrated units, as the paper measured it (II.D): each trial's
# unit is calibrated through the loop first (the six faces, 6 s each, and the constant rates with 1.5-s
# plateaus: scenarios/calibration_quick_constant_rates.yaml), then runs the bench law with its nvm.bin and
# calibration.json. No oven: the trials run at the 25 degC of the calibration, where the faces' and rates'
# offsets already hold the thermal offset. docs/campaigns.md, "Calibrated trials".
name: table3_bench_calibrated
title: "Table III: bench with the servo rig, calibrated units, 4 s, 100 trials"
seed: 2005
trials: 100
error_statistic: max
rows:
  - name: rotation
    scenario: ../bench_rotation_60deg_1hz.yaml
    calibrate: {faces: ../calibration_static_faces.yaml, rates: ../calibration_quick_constant_rates.yaml}
    paper: {me_angle_deg: 1.5, max_angle_deg: 2, sd_angle_deg: 0.3,
            me_displacement_m: 9.0e-3, max_displacement_m: 12.0e-3, sd_displacement_m: 2.0e-3}
  - name: translation
    scenario: ../bench_translation_0p5m_1hz.yaml
    calibrate: {faces: ../calibration_static_faces.yaml, rates: ../calibration_quick_constant_rates.yaml}
    paper: {me_angle_deg: 0.5, max_angle_deg: 0.7, sd_angle_deg: 0.1,
            me_displacement_m: 13.0e-3, max_displacement_m: 18.0e-3, sd_displacement_m: 3.0e-3}
