# Gyroscope calibration (paper II.D): constant rates of 10 to 60 deg/s in both directions about each
# axis, in six mounting orientations (each device axis up and down on the vertical turntable axis).
# Each run: 1-s ramp in, 6 s at the rate, 1-s ramp out, 1 s still; 2-s remounting turns.
name: calibration_constant_rates
duration_s: 664.0        # 6 mountings x (1 s rest + 6 rates x 2 directions x (8 s run + 1 s rest)) + 5 turns x 2 s
seed: 1
motion:
  kind: calibration_rates
  rates_deg_s: [10, 20, 30, 40, 50, 60]
  plateau_s: 6
  ramp_s: 1
  rest_s: 1
  turn_s: 2
device:
  profile: paper
  board_layout: board_4x5cm
