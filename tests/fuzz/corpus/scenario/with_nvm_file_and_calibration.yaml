name: rotation_60deg_1hz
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
device:
  profile: paper
firmware:
  nvm: nvm.bin
  thermal_zeroing: true
reconstruction:
  calibration: calibration.json
  interpolation: linear
