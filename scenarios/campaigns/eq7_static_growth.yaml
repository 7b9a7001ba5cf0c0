# The residual orientation error's growth (paper III.B, eq. 7: 0.02 + 0.03·t + 0.0001·t² deg after drift
# correction; 0.3 deg after 10 s static). 25 units (seeds), still for 30 s, each on the nominal values of
# its profile: the report's growth plot and fit show how far an uncalibrated unit is from eq. 7
# (hil calibrate's unit reaches 0.27 deg after 10 s: docs/reproduction.md). The row static_calibrated
# refits eq. 7 on units calibrated through the loop first, as the paper's was (docs/campaigns.md,
# "Calibrated trials"; the unit's sensors at the device origin, as static_level.yaml's).
name: eq7_static_growth
title: "Eq. 7: growth of the static orientation error over 30 s, 25 units"
seed: 2005
trials: 25
duration_s: 30.0
error_statistic: final
rows:
  - name: static
    scenario: ../static_level.yaml
  - name: static_calibrated
    scenario: ../static_level.yaml
    calibrate: {faces: ../calibration_static_faces_origin.yaml, rates: ../calibration_quick_constant_rates_origin.yaml}
