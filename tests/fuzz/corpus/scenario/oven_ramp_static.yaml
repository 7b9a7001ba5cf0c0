# The unit lying still and level while the oven ramps the air from 25 °C to 35 °C at the paper's
# 0.02 °C/s (II.E), then holds: the gyros' nulls drift with the unit's lagging temperature (docs/device-profile.md).
name: oven_ramp_static
duration_s: 600
seed: 1
motion:
  kind: static
environment:
  temperature_c: 25
  oven:
    initial_c: 25
    stages:
      - {kind: ramp, target_c: 35, rate_c_per_s: 0.02, hold_s: 100}
device:
  profile: paper
