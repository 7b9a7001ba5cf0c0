# The oven of the thermal zeroing (paper II.A): the unit still, its ambient ramped at the paper's
# 0.02 °C/s (II.E) from 15 to 40 °C and held, with the firmware's zeroing off, so that each gyro's
# offset against the unit's own LM335 reading gives the tuning table (hil calibrate, docs/reconstruction.md).
# The unit lags its ambient by its thermal time constant (300 s in the paper profile): the hold lets it settle.
name: calibration_oven
duration_s: 1550.0       # 1250 s of ramp + 300 s hold
seed: 1
motion:
  kind: static
environment:
  temperature_c: 15
  oven:
    initial_c: 15
    stages:
      - {kind: ramp, target_c: 40, rate_c_per_s: 0.02, hold_s: 300}
device:
  profile: paper
  board_layout: board_4x5cm
