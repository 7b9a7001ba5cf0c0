# Regression: thermal zeroing. The unit still at 30 deg C, where the gyros' nominal null drift (4.5
# deg/s/deg C) offsets them by 22.5 deg/s; with the profile's thermal table on, the firmware trims the
# zeroes the gyros digitally from the first scan and trims the amplifier references through the DAC
# at its first status packet (1 s): the gyros read close to zero before the trim and after it
# (docs/firmware.md, "Thermal zeroing").
name: reg_zeroing
duration_s: 3
seed: 1
motion:
  kind: static
environment:
  temperature_c: 30
device:
  profile: ../../tests/harness/run/firmware/zeroing_test.yaml
firmware:
  thermal_zeroing: true
expect:
  summary:
    device.dac_writes: {min: 4}                     # the boot's three, then the trims
    firmware_status.fault_flag_names: {excludes: [thermal_saturated, thermal_out_of_range]}
  channels:
    - {channel: gyro_x, from_s: 0.2, to_s: 0.9, mean: {min: -1, max: 1}}  # before the trim: digital
    - {channel: gyro_x, from_s: 1.5, to_s: 3, mean: {min: -1, max: 1}}  # after it
    - {channel: gyro_z, from_s: 1.5, to_s: 3, mean: {min: -1, max: 1}}
