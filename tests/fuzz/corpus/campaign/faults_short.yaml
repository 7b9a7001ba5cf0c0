# A short fault campaign for the test suite (docs/fault-injection.md, "Campaigns"): the radio kinds, which
# the harness's own channel applies, on the paper's device; 24 trials of 2 s on 2 seeds, each classified
# against its seed's golden twin.
name: faults_short
title: "Radio faults on the paper's device, 2 s, 24 trials"
seed: 16
trials: 24
duration_s: 2.0
transport: inproc
rows:
  - name: rotation
    scenario: ../rotation_60deg_1hz.yaml
faults:
  seeds: 2
  draw:
    - kind: radio_fade
      weight: 2
      target: uplink
      start_s: {uniform: [0.2, 1.5]}
      duration_s: {log_uniform: [0.01, 0.3]}
    - kind: radio_bit_errors
      weight: 2
      target: uplink
      start_s: {uniform: [0.2, 1.5]}
      duration_s: {log_uniform: [0.02, 0.4]}
      value: {log_uniform: [1.0e-4, 1.0e-2]}
    - kind: radio_fade
      target: downlink
      start_s: {uniform: [0.2, 1.5]}
      duration_s: 0.2
pass:
  - {kinds: radio_fade, coverage_at_least: 0.9}
  - {kinds: "radio_*", sdc_at_most: 0}
