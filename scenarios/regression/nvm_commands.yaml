# Regression: the NVM over the downlink. A read of the image's first 8 bytes and a write of a reserved
# byte with its own value are acknowledged ok; the image stays valid (no nvm_invalid flag).
name: reg_nvm_commands
duration_s: 2
seed: 1
motion:
  kind: static
device:
  profile: paper
commands:
  - {at_s: 0.3, command: stop}
  - {at_s: 0.5, command: read_nvm, offset: 0, length: 8}
  - {at_s: 0.7, command: write_nvm, offset: 105, data: [0]}
  - {at_s: 0.9, command: start}
expect:
  summary:
    commands.list[read_nvm].status: {equals: ok}
    commands.list[write_nvm].status: {equals: ok}
    commands.unanswered: {equals: 0}
    commands.accepted: {equals: 4}
    firmware_status.fault_flag_names: {excludes: [nvm_invalid]}
    firmware_status.transmitting: {equals: true}
