# Regression: a corrupt NVM image (one bit of the thermal table flipped, its CRC-32 no longer matches).
# The firmware must flag nvm_invalid in every status packet and keep sampling on nominal values.
name: reg_nvm_corrupt
duration_s: 2
seed: 1
motion:
  kind: static
device:
  profile: paper
firmware:
  nvm: corrupt
expect:
  summary:
    firmware_status.fault_flag_names: {includes: [nvm_invalid]}
    radio.sample_packets: {min: 98}
    radio.sequence_gaps: {equals: 0}
  events:
    - {fault_flag: nvm_invalid, after_s: 0, within_ms: 1100}   # in the first status packet
