# Table II of the paper (section III.C): the Monte Carlo simulation over 4 s, 1000 trials, of the two
# maximal bench laws, with every error source of section II.E drawn per trial (device profile "paper").
# "Simulation" here is the whole simulated device: the commanded law as the truth (no servo), the analog
# chains, the Verilated ADC, the firmware, the radio and the reconstruction (docs/reproduction.md).
name: table2_simulation_4s
title: "Table II: simulation, 4 s, 1000 trials"
seed: 2005
trials: 1000
error_statistic: max
rows:
  - name: rotation
    scenario: ../rotation_60deg_1hz.yaml
    paper: {me_angle_deg: 1.4, max_angle_deg: 2, sd_angle_deg: 0.2,
            me_displacement_m: 8.0e-3, max_displacement_m: 12.0e-3, sd_displacement_m: 2.0e-3}
  - name: translation
    scenario: ../translation_0p5m_1hz.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.7, sd_angle_deg: 0.1,
            me_displacement_m: 12.0e-3, max_displacement_m: 18.0e-3, sd_displacement_m: 3.0e-3}
  # The same laws on the paper's own simulation model (sensors only, ideal electronics): what II.E simulated.
  - name: rotation_paper_sensors
    scenario: ../rotation_60deg_1hz_paper_sensors.yaml
    paper: {me_angle_deg: 1.4, max_angle_deg: 2, sd_angle_deg: 0.2,
            me_displacement_m: 8.0e-3, max_displacement_m: 12.0e-3, sd_displacement_m: 2.0e-3}
  - name: translation_paper_sensors
    scenario: ../translation_0p5m_1hz_paper_sensors.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.7, sd_angle_deg: 0.1,
            me_displacement_m: 12.0e-3, max_displacement_m: 18.0e-3, sd_displacement_m: 3.0e-3}
  # The paper's model exactly as II.E states it: the same sensors, the temperature at the sensor moving at
  # 0.02 °C/s through the trial (its sign drawn per trial), the nominal drift zeroed by the firmware.
  - name: rotation_paper_model
    scenario: ../rotation_60deg_1hz_paper_model.yaml
    paper: {me_angle_deg: 1.4, max_angle_deg: 2, sd_angle_deg: 0.2,
            me_displacement_m: 8.0e-3, max_displacement_m: 12.0e-3, sd_displacement_m: 2.0e-3}
  - name: translation_paper_model
    scenario: ../translation_0p5m_1hz_paper_model.yaml
    paper: {me_angle_deg: 0.4, max_angle_deg: 0.7, sd_angle_deg: 0.1,
            me_displacement_m: 12.0e-3, max_displacement_m: 18.0e-3, sd_displacement_m: 3.0e-3}
