# The default scenario (rotation_60deg_1hz.yaml) with the board's battery measured, for the faults that
# need it (battery_sag). The paper puts the battery in the unit beside the radio (II.B) without its
# voltage; 3.7 V is a single lithium-ion cell's nominal voltage.
name: rotation_60deg_1hz_battery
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
  battery_v: 3.7
