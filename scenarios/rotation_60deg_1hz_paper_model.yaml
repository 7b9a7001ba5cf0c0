# scenarios/rotation_60deg_1hz.yaml on the paper's simulation model exactly as section II.E states it (profile
# paper_sensors: the II.E sensor errors on ideal electronics, the temperature at the sensor): the sensor's
# temperature varies at the paper's 0.02 °C/s over the trial from the 25 °C of zeroing, its sign drawn per
# trial from the seed; the firmware's zeroing compensates the nominal drift (4.5 deg/s/°C), the per-trial
# offset error e0 (up to 5 deg/s/°C) is left. For the campaigns of Tables I and II (docs/reproduction.md).
name: rotation_60deg_1hz_paper_model
duration_s: 4.0
seed: 1
motion:
  kind: rotation
  axis: z
  shape: one_minus_cos
  amplitude_deg: 60
  frequency_hz: 1
  periods: 0            # 0: repeat until the end of the run
environment:
  temperature_c: 25
  oven:                 # the sensor's temperature moves at 0.02 °C/s through the trial, up or down by the seed
    initial_c: 25
    stages:
      - {kind: ramp, target_c: 35, rate_c_per_s: 0.02, direction: per_trial}
device:
  profile: paper_sensors
firmware:
  thermal_zeroing: true  # the drift compensation of II.E: the nominal drift law in the firmware's table
