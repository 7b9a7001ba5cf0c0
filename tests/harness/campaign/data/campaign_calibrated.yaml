# A calibrated campaign for the test suite: each trial's unit is calibrated through the loop first.
name: calibrated
seed: 11
trials: 2
duration_s: 4.0
rows:
  - name: rotation
    scenario: ../../../../scenarios/rotation_60deg_1hz.yaml
    calibrate: {faces: calibration_faces.yaml, rates: calibration_short_rates.yaml}
