# The candidate definitions of the paper's displacement figures (issue: "The displacement figures";
# docs/reproduction.md, "Displacement"), run on the paper's simulation model as II.E states it, at 1 s
# (Table I) and 4 s (Table II), and without gravity. Every trial reports our figure (|p_est − p_true|)
# and the candidates (true_tilt, detrended_linear, detrended_quadratic); the report's candidates table
# sets each beside the paper's column. No device parameter differs from the tables' rows.
name: displacement_candidates
title: "Displacement: the candidate definitions on the paper's model"
seed: 2005
trials: 200
error_statistic: max
displacement_candidates: true
rows:
  - name: rotation_1s
    scenario: ../rotation_60deg_1hz_paper_model.yaml
    duration_s: 1
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.5, sd_angle_deg: 0.08,
            me_displacement_m: 2.0e-3, max_displacement_m: 3.0e-3, sd_displacement_m: 0.5e-3}
  - name: translation_1s
    scenario: ../translation_0p5m_1hz_paper_model.yaml
    duration_s: 1
    paper: {me_angle_deg: 0.1, max_angle_deg: 0.2, sd_angle_deg: 0.05,
            me_displacement_m: 4.0e-3, max_displacement_m: 5.0e-3, sd_displacement_m: 1.0e-3}
  - name: rotation_4s
    scenario: ../rotation_60deg_1hz_paper_model.yaml
    paper: {me_angle_deg: 1.4, max_angle_deg: 2, sd_angle_deg: 0.2,
            me_displacement_m: 8.0e-3, max_displacement_m: 12.0e-3, sd_displacement_m: 2.0e-3}
  - name: translation_4s
    scenario: ../translation_0p5m_1hz_paper_model.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.7, sd_angle_deg: 0.1,
            me_displacement_m: 12.0e-3, max_displacement_m: 18.0e-3, sd_displacement_m: 3.0e-3}
  # A simulation without gravity: no tilt to leak it.
  - name: rotation_1s_no_gravity
    scenario: ../rotation_60deg_1hz_paper_model_no_gravity.yaml
    duration_s: 1
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.5, sd_angle_deg: 0.08,
            me_displacement_m: 2.0e-3, max_displacement_m: 3.0e-3, sd_displacement_m: 0.5e-3}
  - name: translation_1s_no_gravity
    scenario: ../translation_0p5m_1hz_paper_model_no_gravity.yaml
    duration_s: 1
    paper: {me_angle_deg: 0.1, max_angle_deg: 0.2, sd_angle_deg: 0.05,
            me_displacement_m: 4.0e-3, max_displacement_m: 5.0e-3, sd_displacement_m: 1.0e-3}
  - name: rotation_4s_no_gravity
    scenario: ../rotation_60deg_1hz_paper_model_no_gravity.yaml
    paper: {me_angle_deg: 1.4, max_angle_deg: 2, sd_angle_deg: 0.2,
            me_displacement_m: 8.0e-3, max_displacement_m: 12.0e-3, sd_displacement_m: 2.0e-3}
  - name: translation_4s_no_gravity
    scenario: ../translation_0p5m_1hz_paper_model_no_gravity.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.7, sd_angle_deg: 0.1,
            me_displacement_m: 12.0e-3, max_displacement_m: 18.0e-3, sd_displacement_m: 3.0e-3}
