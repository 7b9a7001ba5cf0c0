# Every expectation holds: the ideal device lying still raises the firmware's stuck-channel check once
# its codes have not moved for 200 scans (1 s), and nothing else goes wrong.
name: expect_pass
duration_s: 2.5
seed: 1
motion:
  kind: static
device:
  profile: ideal
expect:
  summary:
    radio.sequence_gaps: {max: 0}
    radio.accounted: {equals: true}
    status_stream.fault_flags_seen_names: {includes: [stuck, plausibility]}
  events:
    - {fault_flag: stuck, after_s: 1.0, within_ms: 1100}
