# Table I of the paper (section III.C): the Monte Carlo simulation over 1 s, 1000 trials, of the two
# maximal bench laws, every error source of section II.E drawn per trial (device profile "paper").
# The whole simulated device runs; the truth is the commanded law (no servo). docs/reproduction.md.
name: table1_simulation_1s
title: "Table I: simulation, 1 s, 1000 trials"
seed: 2005
trials: 1000
duration_s: 1.0
error_statistic: max
rows:
  - name: rotation
    scenario: ../rotation_60deg_1hz.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.5, sd_angle_deg: 0.08,
            me_displacement_m: 2.0e-3, max_displacement_m: 3.0e-3, sd_displacement_m: 0.5e-3}
  - name: translation
    scenario: ../translation_0p5m_1hz.yaml
    paper: {me_angle_deg: 0.1, max_angle_deg: 0.2, sd_angle_deg: 0.05,
            me_displacement_m: 4.0e-3, max_displacement_m: 5.0e-3, sd_displacement_m: 1.0e-3}
  # The same laws on the paper's own simulation model (sensors only, ideal electronics): what II.E simulated.
  - name: rotation_paper_sensors
    scenario: ../rotation_60deg_1hz_paper_sensors.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.5, sd_angle_deg: 0.08,
            me_displacement_m: 2.0e-3, max_displacement_m: 3.0e-3, sd_displacement_m: 0.5e-3}
  - name: translation_paper_sensors
    scenario: ../translation_0p5m_1hz_paper_sensors.yaml
    paper: {me_angle_deg: 0.1, max_angle_deg: 0.2, sd_angle_deg: 0.05,
            me_displacement_m: 4.0e-3, max_displacement_m: 5.0e-3, sd_displacement_m: 1.0e-3}
  # The paper's model exactly as II.E states it: the same sensors, the temperature at the sensor moving at
  # 0.02 °C/s through the trial (its sign drawn per trial), the nominal drift zeroed by the firmware.
  - name: rotation_paper_model
    scenario: ../rotation_60deg_1hz_paper_model.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.5, sd_angle_deg: 0.08,
            me_displacement_m: 2.0e-3, max_displacement_m: 3.0e-3, sd_displacement_m: 0.5e-3}
  - name: translation_paper_model
    scenario: ../translation_0p5m_1hz_paper_model.yaml
    paper: {me_angle_deg: 0.1, max_angle_deg: 0.2, sd_angle_deg: 0.05,
            me_displacement_m: 4.0e-3, max_displacement_m: 5.0e-3, sd_displacement_m: 1.0e-3}
