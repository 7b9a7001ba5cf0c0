#include "hil/run/summary_schema.hpp"

#include <sstream>

namespace hil::harness {

const std::vector<SummaryPath>& summary_schema() {
  // Written by runner.cpp (head, status, radio, device, links), the receiver (channels, firmware_status,
  // status_stream), the pose comparison (pose), the rig outputs (rig, vicon), the downlink (commands) and
  // the regression layer (expectations).
  static const std::vector<SummaryPath> schema = {
      {"adc_errors.gain_error", SummaryValue::number},
      {"adc_errors.inl_bow_lsb", SummaryValue::number},
      {"adc_errors.max_abs_dnl_lsb", SummaryValue::number},
      {"adc_errors.max_abs_inl_lsb", SummaryValue::number},
      {"adc_errors.offset_lsb", SummaryValue::number},
      {"adc_errors.reference_error", SummaryValue::number},
      {"adc_errors.rng_stream", SummaryValue::number},
      {"chain_errors[].amplifier_gain_error", SummaryValue::number},
      {"chain_errors[].amplifier_offset_v", SummaryValue::number},
      {"chain_errors[].filter_cutoff_hz", SummaryValue::number},
      {"chain_errors[].filter_q", SummaryValue::number},
      {"chain_errors[].name", SummaryValue::text},
      {"chain_errors[].rng_stream", SummaryValue::number},
      {"channels[].compared_samples", SummaryValue::number},
      {"channels[].lsb", SummaryValue::number},
      {"channels[].max", SummaryValue::number},
      {"channels[].max_error", SummaryValue::number},
      {"channels[].mean", SummaryValue::number},
      {"channels[].min", SummaryValue::number},
      {"channels[].name", SummaryValue::text},
      {"channels[].rms_error", SummaryValue::number},
      {"channels[].samples", SummaryValue::number},
      {"channels[].unit", SummaryValue::text},
      {"commands.accepted", SummaryValue::number},
      {"commands.accounted", SummaryValue::boolean},
      {"commands.acknowledged", SummaryValue::number},
      {"commands.acks_type_mismatch", SummaryValue::number},
      {"commands.acks_unmatched", SummaryValue::number},
      {"commands.by_status.*", SummaryValue::number},
      {"commands.downlink_bytes", SummaryValue::number},
      {"commands.list[].ack_latency_s", SummaryValue::number},
      {"commands.list[].command", SummaryValue::text},
      {"commands.list[].scenario_line", SummaryValue::number},
      {"commands.list[].sequence", SummaryValue::number},
      {"commands.list[].status", SummaryValue::text},
      {"commands.list[].t_s", SummaryValue::number},
      {"commands.not_sent", SummaryValue::number},
      {"commands.raw_packets_sent", SummaryValue::number},
      {"commands.rejected", SummaryValue::number},
      {"commands.sent", SummaryValue::number},
      {"commands.unanswered", SummaryValue::number},
      {"device.adc_clock_cycles", SummaryValue::number},
      {"device.adc_overruns", SummaryValue::number},
      {"device.adc_scans", SummaryValue::number},
      {"device.analog_steps", SummaryValue::number},
      {"device.dac_writes", SummaryValue::number},
      {"device.downlink_bytes_in", SummaryValue::number},
      {"device.downlink_bytes_out", SummaryValue::number},
      {"device.modem_bytes_queued", SummaryValue::number},
      {"device.modem_overflow_bytes", SummaryValue::number},
      {"device.modem_radio_bytes_out", SummaryValue::number},
      {"device.modem_uart_bytes_in", SummaryValue::number},
      {"device.saturated_by_channel", SummaryValue::list},
      {"device.saturated_samples", SummaryValue::number},
      {"device.unit_temperature_c", SummaryValue::number},
      {"device_profile", SummaryValue::text},
      {"device_time_s", SummaryValue::number},
      {"error.node", SummaryValue::text},
      {"error.t_s", SummaryValue::number},
      {"error.what", SummaryValue::text},
      {"expectations.failed", SummaryValue::number},
      {"expectations.list[].actual", SummaryValue::text},
      {"expectations.list[].expected", SummaryValue::text},
      {"expectations.list[].kind", SummaryValue::text},
      {"expectations.list[].name", SummaryValue::text},
      {"expectations.list[].passed", SummaryValue::boolean},
      {"expectations.list[].scenario_line", SummaryValue::number},
      {"expectations.passed", SummaryValue::number},
      {"filter_lag_s", SummaryValue::number},
      {"firmware_resets[].cause", SummaryValue::text},
      {"firmware_resets[].t_s", SummaryValue::number},
      {"firmware_status.adc_overruns", SummaryValue::number},
      {"firmware_status.battery_mv", SummaryValue::number},
      {"firmware_status.commands_received", SummaryValue::number},
      {"firmware_status.commands_rejected", SummaryValue::number},
      {"firmware_status.dac_codes", SummaryValue::list},
      {"firmware_status.fault_flag_names", SummaryValue::list},
      {"firmware_status.fault_flags", SummaryValue::number},
      {"firmware_status.firmware_version", SummaryValue::text},
      {"firmware_status.last_temperature_code", SummaryValue::number},
      {"firmware_status.packets_sent", SummaryValue::number},
      {"firmware_status.reset_cause", SummaryValue::text},
      {"firmware_status.resets", SummaryValue::number},
      {"firmware_status.sample_crc32", SummaryValue::number},
      {"firmware_status.sample_packets_in_interval", SummaryValue::number},
      {"firmware_status.scan_period_us", SummaryValue::number},
      {"firmware_status.transmitting", SummaryValue::boolean},
      {"firmware_status.tx_overflows", SummaryValue::number},
      {"firmware_status.uptime_ms", SummaryValue::number},
      {"links.device.bytes_received", SummaryValue::number},
      {"links.device.bytes_sent", SummaryValue::number},
      {"links.device.endpoint_kind", SummaryValue::text},
      {"links.device.frames_received", SummaryValue::number},
      {"links.device.frames_sent", SummaryValue::number},
      {"links.firmware.bytes_received", SummaryValue::number},
      {"links.firmware.bytes_sent", SummaryValue::number},
      {"links.firmware.endpoint_kind", SummaryValue::text},
      {"links.firmware.frames_received", SummaryValue::number},
      {"links.firmware.frames_sent", SummaryValue::number},
      {"links.rig.bytes_received", SummaryValue::number},
      {"links.rig.bytes_sent", SummaryValue::number},
      {"links.rig.endpoint_kind", SummaryValue::text},
      {"links.rig.frames_received", SummaryValue::number},
      {"links.rig.frames_sent", SummaryValue::number},
      {"nvm.image_bytes", SummaryValue::number},
      {"nvm.source", SummaryValue::text},
      {"nvm.thermal_zeroing", SummaryValue::boolean},
      {"pose.angle_error.final_deg", SummaryValue::number},
      {"pose.angle_error.max_deg", SummaryValue::number},
      {"pose.angle_error.mean_deg", SummaryValue::number},
      {"pose.angle_error.rms_deg", SummaryValue::number},
      {"pose.calibration", SummaryValue::text},
      {"pose.displacement_error.final_m", SummaryValue::number},
      {"pose.displacement_error.max_m", SummaryValue::number},
      {"pose.displacement_error.mean_m", SummaryValue::number},
      {"pose.displacement_error.rms_m", SummaryValue::number},
      {"pose.error", SummaryValue::text},
      {"pose.final_position_m", SummaryValue::list},
      {"pose.initial_state", SummaryValue::text},
      {"pose.interpolation", SummaryValue::text},
      {"pose.lag_s", SummaryValue::number},
      {"pose.pitch_error.final_deg", SummaryValue::number},
      {"pose.pitch_error.max_deg", SummaryValue::number},
      {"pose.pitch_error.mean_deg", SummaryValue::number},
      {"pose.pitch_error.rms_deg", SummaryValue::number},
      {"pose.png", SummaryValue::text},
      {"pose.reference", SummaryValue::text},
      {"pose.roll_error.final_deg", SummaryValue::number},
      {"pose.roll_error.max_deg", SummaryValue::number},
      {"pose.roll_error.mean_deg", SummaryValue::number},
      {"pose.roll_error.rms_deg", SummaryValue::number},
      {"pose.sagittal.anteroposterior_error.final_m", SummaryValue::number},
      {"pose.sagittal.anteroposterior_error.max_m", SummaryValue::number},
      {"pose.sagittal.anteroposterior_error.mean_m", SummaryValue::number},
      {"pose.sagittal.anteroposterior_error.rms_m", SummaryValue::number},
      {"pose.sagittal.pitch_error.final_deg", SummaryValue::number},
      {"pose.sagittal.pitch_error.max_deg", SummaryValue::number},
      {"pose.sagittal.pitch_error.mean_deg", SummaryValue::number},
      {"pose.sagittal.pitch_error.rms_deg", SummaryValue::number},
      {"pose.sagittal.vertical_error.final_m", SummaryValue::number},
      {"pose.sagittal.vertical_error.max_m", SummaryValue::number},
      {"pose.sagittal.vertical_error.mean_m", SummaryValue::number},
      {"pose.sagittal.vertical_error.rms_m", SummaryValue::number},
      {"pose.samples", SummaryValue::number},
      {"pose.series.angle_error_deg", SummaryValue::list},
      {"pose.series.displacement_error_m", SummaryValue::list},
      {"pose.series.t_s", SummaryValue::list},
      {"pose.solver.max_orthogonality_error", SummaryValue::number},
      {"pose.solver.quadrature_evaluations", SummaryValue::number},
      {"pose.solver.rhs_evaluations", SummaryValue::number},
      {"pose.solver.steps", SummaryValue::number},
      {"pose.t_first_s", SummaryValue::number},
      {"pose.t_last_s", SummaryValue::number},
      {"pose.yaw_error.final_deg", SummaryValue::number},
      {"pose.yaw_error.max_deg", SummaryValue::number},
      {"pose.yaw_error.mean_deg", SummaryValue::number},
      {"pose.yaw_error.rms_deg", SummaryValue::number},
      {"quantum_ns", SummaryValue::number},
      {"radio.accounted", SummaryValue::boolean},
      {"radio.ack_packets", SummaryValue::number},
      {"radio.bytes_received", SummaryValue::number},
      {"radio.bytes_sent", SummaryValue::number},
      {"radio.bytes_skipped", SummaryValue::number},
      {"radio.crc_rejected", SummaryValue::number},
      {"radio.duplicates", SummaryValue::number},
      {"radio.end_to_end.intervals_checked", SummaryValue::number},
      {"radio.end_to_end.intervals_failed", SummaryValue::number},
      {"radio.end_to_end.intervals_unverifiable", SummaryValue::number},
      {"radio.header_rejected", SummaryValue::number},
      {"radio.packets_dropped_in_firmware", SummaryValue::number},
      {"radio.packets_lost", SummaryValue::number},
      {"radio.packets_received", SummaryValue::number},
      {"radio.packets_sent", SummaryValue::number},
      {"radio.radio_bin_sha256", SummaryValue::text},
      {"radio.sample_packets", SummaryValue::number},
      {"radio.sequence_gaps", SummaryValue::number},
      {"radio.status_packets", SummaryValue::number},
      {"radio.uart_bytes_lost_at_reset", SummaryValue::number},
      {"radio.uart_bytes_rejected", SummaryValue::number},
      {"radio.uart_rx_overrun_bytes", SummaryValue::number},
      {"random.generator", SummaryValue::text},
      {"random.seed", SummaryValue::number},
      {"random.streams", SummaryValue::text},
      {"realtime_factor", SummaryValue::number},
      {"rig.board_layout", SummaryValue::text},
      {"rig.locomotion.anteroposterior_m", SummaryValue::number},
      {"rig.locomotion.drawn_from", SummaryValue::text},
      {"rig.locomotion.duration_s", SummaryValue::number},
      {"rig.locomotion.peak_pitch_deg", SummaryValue::number},
      {"rig.locomotion.peak_pitch_fraction", SummaryValue::number},
      {"rig.locomotion.vertical_m", SummaryValue::number},
      {"rig.locomotion.vertical_onset_fraction", SummaryValue::number},
      {"rig.motion_kind", SummaryValue::text},
      {"rig.paper_rig_figure.angle_deg", SummaryValue::number},
      {"rig.paper_rig_figure.position_m", SummaryValue::number},
      {"rig.paper_rig_figure.source", SummaryValue::text},
      {"rig.recorded.file", SummaryValue::text},
      {"rig.recorded.lambda", SummaryValue::number},
      {"rig.recorded.mean_rate_hz", SummaryValue::number},
      {"rig.recorded.noise_gain.acceleration_m_s2_per_m", SummaryValue::number},
      {"rig.recorded.noise_gain.angular_acceleration_rad_s2_per_rad", SummaryValue::number},
      {"rig.recorded.noise_gain.meaning", SummaryValue::text},
      {"rig.recorded.noise_gain.rate_rad_s_per_rad", SummaryValue::number},
      {"rig.recorded.noise_gain.velocity_m_s_per_m", SummaryValue::number},
      {"rig.recorded.samples", SummaryValue::number},
      {"rig.recorded.smoother", SummaryValue::text},
      {"rig.recorded.smoothing_hz", SummaryValue::number},
      {"rig.recorded.span_s", SummaryValue::number},
      {"rig.servo.axis", SummaryValue::text},
      {"rig.servo.coulomb_friction_nm", SummaryValue::number},
      {"rig.servo.current_limit_a", SummaryValue::number},
      {"rig.servo.drive_ratio_m_per_rad", SummaryValue::number},
      {"rig.servo.gear_ratio", SummaryValue::number},
      {"rig.servo.payload_inertia_kg_m2", SummaryValue::number},
      {"rig.servo.payload_mass_kg", SummaryValue::number},
      {"rig.servo.trajectory_files", SummaryValue::list},
      {"rig.servo.viscous_friction_nm_s_per_rad", SummaryValue::number},
      {"rig.tracking_error.against", SummaryValue::text},
      {"rig.tracking_error.angle_max_deg", SummaryValue::number},
      {"rig.tracking_error.angle_rms_deg", SummaryValue::number},
      {"rig.tracking_error.position_max_m", SummaryValue::number},
      {"rig.tracking_error.position_rms_m", SummaryValue::number},
      {"rig.tracking_error.rate_hz", SummaryValue::number},
      {"rig.tracking_error.samples", SummaryValue::number},
      {"rig.truth", SummaryValue::text},
      {"rig.within_paper_figure", SummaryValue::boolean},
      {"scenario", SummaryValue::text},
      {"scenario_file", SummaryValue::text},
      {"seed", SummaryValue::number},
      {"sensor_errors[].cross_axis", SummaryValue::list},
      {"sensor_errors[].misalignment_rad", SummaryValue::number},
      {"sensor_errors[].name", SummaryValue::text},
      {"sensor_errors[].offset_unit", SummaryValue::number},
      {"sensor_errors[].position_m", SummaryValue::list},
      {"sensor_errors[].rng_stream", SummaryValue::number},
      {"sensor_errors[].sensitive_axis", SummaryValue::list},
      {"sensor_errors[].sensitivity_error", SummaryValue::number},
      {"sensor_errors[].thermal_offset_unit_per_c", SummaryValue::number},
      {"status", SummaryValue::text},
      {"status_stream.fault_flags_raised[].flag", SummaryValue::text},
      {"status_stream.fault_flags_raised[].t_s", SummaryValue::number},
      {"status_stream.fault_flags_seen", SummaryValue::number},
      {"status_stream.fault_flags_seen_names", SummaryValue::list},
      {"status_stream.reboots[].first_status_t_s", SummaryValue::number},
      {"status_stream.reboots[].reset_cause", SummaryValue::text},
      {"status_stream.reboots[].resets", SummaryValue::number},
      {"status_stream.reboots[].uptime_ms", SummaryValue::number},
      {"status_stream.status_packets_with_faults", SummaryValue::number},
      {"transport", SummaryValue::text},
      {"vicon.fit_rms_max_m", SummaryValue::number},
      {"vicon.frames", SummaryValue::number},
      {"vicon.marker_noise_sd_m", SummaryValue::number},
      {"vicon.paper_vicon_figure.angle_deg", SummaryValue::number},
      {"vicon.paper_vicon_figure.position_m", SummaryValue::number},
      {"vicon.paper_vicon_figure.source", SummaryValue::text},
      {"vicon.reconstruction_error.against", SummaryValue::text},
      {"vicon.reconstruction_error.angle_max_deg", SummaryValue::number},
      {"vicon.reconstruction_error.angle_rms_deg", SummaryValue::number},
      {"vicon.reconstruction_error.position_max_m", SummaryValue::number},
      {"vicon.reconstruction_error.position_rms_m", SummaryValue::number},
      {"vicon.reconstruction_error.samples", SummaryValue::number},
      {"vicon.rng.seed", SummaryValue::number},
      {"vicon.rng.stream", SummaryValue::number},
      {"vicon.sample_rate_hz", SummaryValue::number},
      {"vicon.trigger.meaning", SummaryValue::text},
      {"vicon.trigger.offset_ns", SummaryValue::number},
      {"wall_time_s", SummaryValue::number},
      {"warnings", SummaryValue::list},
      {"commands.ack_timeout_s", SummaryValue::number},
      {"commands.list[].attempts", SummaryValue::number},
      {"commands.list[].duplicate_acks", SummaryValue::number},
      {"commands.retransmissions", SummaryValue::number},
      {"commands.retries", SummaryValue::number},
      {"radio.link_status", SummaryValue::text},
      {"radio.packets_lost_after_last_received", SummaryValue::number},
      {"radio.payload_rejected", SummaryValue::number},
      {"radio.reboots_seen", SummaryValue::number},
  };
  return schema;
}

std::string summary_pattern_of(const std::string& path) {
  std::string pattern;
  std::string key;
  size_t i = 0;
  auto end_key = [&]() {
    if (key.empty()) return false;
    pattern += key;
    key.clear();
    return true;
  };
  while (i < path.size()) {
    const char c = path[i];
    if (c == '.') {
      if (!end_key()) return "";
      pattern += '.';
      ++i;
    } else if (c == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1 || !end_key()) return "";
      if (path.find('[', i + 1) < close) return "";
      pattern += "[]";
      i = close + 1;
      if (i < path.size() && path[i] != '.') return "";
      if (i == path.size()) return pattern;  // a path ends at a key, never at an element
      key.clear();
      ++i;  // the dot
      pattern += '.';
    } else if (c == ']') {
      return "";
    } else {
      key += c;
      ++i;
    }
  }
  if (!end_key()) return "";
  return pattern;
}

namespace {

std::vector<std::string> split_dots(const std::string& text) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

bool matches(const std::string& pattern, const std::string& concrete) {
  const auto p = split_dots(pattern), c = split_dots(concrete);
  if (p.size() != c.size()) return false;
  for (size_t k = 0; k < p.size(); ++k) {
    if (p[k] != "*" && p[k] != c[k]) return false;
  }
  return true;
}

}  // namespace

const SummaryPath* find_summary_path(const std::string& path) {
  const std::string pattern = summary_pattern_of(path);
  if (pattern.empty() || pattern.back() == ']') return nullptr;
  for (const auto& entry : summary_schema()) {
    if (matches(entry.pattern, pattern)) return &entry;
  }
  return nullptr;
}

}  // namespace hil::harness
