# Table III of the paper (section III.C): the bench, 4 s, 100 trials of each maximal law, with the
# DMC-1410 servo in the loop (its achieved motion is the truth) and the 4 x 5 cm board's lever arms.
name: table3_bench
title: "Table III: bench with the servo rig, 4 s, 100 trials"
seed: 2005
trials: 100
error_statistic: max
rows:
  - name: rotation
    scenario: ../bench_rotation_60deg_1hz.yaml
    paper: {me_angle_deg: 1.5, max_angle_deg: 2, sd_angle_deg: 0.3,
            me_displacement_m: 9.0e-3, max_displacement_m: 12.0e-3, sd_displacement_m: 2.0e-3}
  - name: translation
    scenario: ../bench_translation_0p5m_1hz.yaml
    paper: {me_angle_deg: 0.5, max_angle_deg: 0.7, sd_angle_deg: 0.1,
            me_displacement_m: 13.0e-3, max_displacement_m: 18.0e-3, sd_displacement_m: 3.0e-3}
