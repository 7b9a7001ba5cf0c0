# The unit lying still and level: gravity on +z of the accelerometers, zero rates.
name: static_level
duration_s: 2.0
seed: 1
motion:
  kind: static
environment:
  temperature_c: 25
device:
  profile: paper
