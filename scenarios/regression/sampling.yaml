# Regression: sampling and packetising. The default rotation law (0 -> 60 deg -> 0 about z at 1 Hz) on
# the paper profile for 2 s: every packet crosses the link, the status packets' end-to-end CRC checks out,
# the decoded gyro follows the imposed rate (peak pi * 60 deg * 1 Hz = 188.5 deg/s) within the noise and
# the 12-bit step, and the reconstruction stays within a degree.
name: reg_sampling
duration_s: 2
seed: 1
motion:
  kind: rotation
  axis: z
  amplitude_deg: 60
  frequency_hz: 1
device:
  profile: paper
expect:
  summary:
    status: {equals: ok}
    radio.packets_lost: {equals: 0}
    radio.sequence_gaps: {equals: 0}
    radio.crc_rejected: {equals: 0}
    radio.accounted: {equals: true}
    radio.sample_packets: {min: 98, max: 100}         # 200 Hz scans, 4 per packet
    radio.end_to_end.intervals_failed: {equals: 0}
    firmware_status.scan_period_us: {equals: 5000}
    firmware_status.fault_flag_names: {excludes: [stuck, rail, out_of_range, noisy, nvm_invalid]}
    device.adc_overruns: {equals: 0}
    pose.angle_error.max_deg: {max: 1.0}
  channels:
    - {channel: gyro_z, rms_error: {max: 1.0}, max: {min: 186, max: 191}}
    - {channel: acc_z, mean: {min: 9.7, max: 9.9}}   # gravity on the vertical accelerometer
