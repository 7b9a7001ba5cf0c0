# The closed-loop thermal zeroing check (docs/testing.md): the unit still and level while the oven ramps
# the air at the paper's 0.02 °C/s [II.E] for 60 s, from 30 °C (where the nominal gyro offset, 22.5 deg/s,
# is beyond the DAC's hysteresis, so the firmware trims it at its first status packet) to 31.2 °C.
name: zeroing_ramp
duration_s: 62
seed: 1
motion:
  kind: static
environment:
  temperature_c: 30
  oven:
    initial_c: 30
    stages:
      - {kind: ramp, target_c: 31.2, rate_c_per_s: 0.02, hold_s: 2}
device:
  profile: zeroing_test.yaml
firmware:
  thermal_zeroing: true
