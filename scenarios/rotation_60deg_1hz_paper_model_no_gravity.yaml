# scenarios/rotation_60deg_1hz_paper_model.yaml without gravity (environment.gravity_m_s2: 0): one of the candidate
# readings of the paper's displacement figures (docs/reproduction.md, "Displacement"): a simulation that left
# gravity out has no tilt to leak it into the position.
name: rotation_60deg_1hz_paper_model_no_gravity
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
  gravity_m_s2: 0
  oven:                 # the sensor's temperature moves at 0.02 °C/s through the trial, up or down by the seed
    initial_c: 25
    stages:
      - {kind: ramp, target_c: 35, rate_c_per_s: 0.02, direction: per_trial}
device:
  profile: paper_sensors
firmware:
  thermal_zeroing: true  # the drift compensation of II.E: the nominal drift law in the firmware's table
