# A short campaign for the test suite: two rows of the paper's laws, 1 s each, six trials per row.
name: small
title: "A short campaign (tests)"
seed: 11
trials: 6
duration_s: 1.0
rows:
  - name: rotation
    scenario: ../rotation_60deg_1hz.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.5, sd_angle_deg: 0.08,
            me_displacement_m: 2.0e-3, max_displacement_m: 3.0e-3, sd_displacement_m: 0.5e-3}
  - name: translation
    scenario: ../translation_0p5m_1hz.yaml
pass:
  - {row: rotation, statistic: max_angle_deg, below: 90}
