# A short gyro calibration for the calibrated-campaign test: two rates both ways about each axis in six
# mountings, 1.5-s plateaus (the whole II.D schedule is scenarios/calibration_quick_constant_rates.yaml).
name: calibration_short_rates
duration_s: 100.0        # 6 mountings x (1 s rest + 4 x (0.5 + 1.5 + 0.5 + 1) s) + 5 turns x 2 s
seed: 1
motion:
  kind: calibration_rates
  rates_deg_s: [30, 60]
  plateau_s: 1.5
  ramp_s: 0.5
  rest_s: 1
  turn_s: 2
device:
  profile: paper
