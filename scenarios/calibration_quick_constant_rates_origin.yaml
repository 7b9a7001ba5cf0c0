# scenarios/calibration_quick_constant_rates.yaml for a unit whose sensors sit at the device origin (no board_layout), as the
# locomotion scenarios' unit: what the calibrated Table IV calibrates (campaigns/table4_locomotion_calibrated.yaml).
# The gyroscopes' calibration of scenarios/calibration_constant_rates.yaml (paper II.D: 10 to 60 deg/s both
# ways about each axis, six mountings) with shorter windows, for campaigns that calibrate every trial's unit
# (docs/campaigns.md, "Calibrated trials"): 1.5-s plateaus behind 0.5-s ramps, 1-s rests. Each plateau still
# averages about 1 s of scans after the chain has settled (0.48 s), 200 scans: with the paper's 0.1 deg/s
# noise, 0.007 deg/s per point, far below the 0.3 % fs (0.9 deg/s) of III.A.
name: calibration_quick_constant_rates_origin
duration_s: 268.0        # 6 mountings x (1 s rest + 12 x (0.5 + 1.5 + 0.5 + 1) s) + 5 turns x 2 s
seed: 1
motion:
  kind: calibration_rates
  rates_deg_s: [10, 20, 30, 40, 50, 60]
  plateau_s: 1.5
  ramp_s: 0.5
  rest_s: 1
  turn_s: 2
device:
  profile: paper
