#include "hil/radio/receiver.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "hil/report/plot.hpp"

namespace hil::harness {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}

std::string reset_cause_name(std::uint8_t cause) {
  switch (cause) {
    case 0: return "power_on";
    case 1: return "watchdog";
    case 2: return "software";
    case 3: return "brown_out";
    default: return "cause_" + std::to_string(cause);
  }
}

std::vector<std::string> fault_flag_names(std::uint16_t flags) {
  static const char* const kNames[16] = {"nvm_invalid", "watchdog_reset", "thermal_saturated", "plausibility",
                                         "stuck", "rail", "out_of_range", "noisy", "channel_acc_x", "channel_acc_y",
                                         "channel_acc_z", "channel_gyro_x", "channel_gyro_y", "channel_gyro_z",
                                         "channel_temp", "thermal_out_of_range"};
  std::vector<std::string> names;
  for (int bit = 0; bit < 16; ++bit) {
    if (flags & (1u << bit)) names.emplace_back(kNames[bit]);
  }
  return names;
}

nlohmann::json status_json(const StatusPayload& s) {
  return {{"packets_sent", s.packets_sent},
          {"tx_overflows", s.tx_overflows},
          {"adc_overruns", s.adc_overruns},
          {"fault_flags", s.fault_flags},
          {"fault_flag_names", fault_flag_names(s.fault_flags)},
          {"last_temperature_code", s.last_temperature_code},
          {"firmware_version", std::to_string(s.firmware_version_major) + "." + std::to_string(s.firmware_version_minor)},
          {"uptime_ms", s.uptime_ms},
          {"battery_mv", s.battery_mv},
          {"commands_received", s.commands_received},
          {"commands_rejected", s.commands_rejected},
          {"resets", s.resets},
          {"reset_cause", reset_cause_name(s.reset_cause)},
          {"transmitting", (s.state & 1u) != 0},
          {"scan_period_us", s.scan_period_us},
          {"dac_codes", std::vector<int>(s.dac_codes.begin(), s.dac_codes.end())},
          {"sample_packets_in_interval", s.sample_packets},
          {"sample_crc32", s.sample_crc32}};
}

Receiver::Receiver(const hil::v1::DeviceProfile& profile, const std::filesystem::path& samples_csv, bool plot)
    : scans_(1 + kRadioChannels), truth_(1 + kRadioChannels), plot_(plot) {
  channels_.reserve(profile.channels_size());
  std::vector<const hil::v1::AnalogChannel*> by_mux(7, nullptr);
  for (const auto& c : profile.channels()) by_mux[c.mux_input()] = &c;
  for (const auto* c : by_mux) {
    Channel channel{c->name(), "", c->kind(), std::max(0, static_cast<int>(c->axis()) - 1), 1.0,
                    hil::device::NominalConversion(*c, profile), SeriesDecimator(), SeriesDecimator()};
    switch (c->kind()) {
      case hil::v1::CHANNEL_KIND_ACCELEROMETER: channel.unit = "m_s2"; break;
      case hil::v1::CHANNEL_KIND_GYROSCOPE:
        channel.unit = "deg_s";
        channel.display_scale = kRadToDeg;
        break;
      default: channel.unit = "c"; break;
    }
    channels_.push_back(std::move(channel));
  }
  filter_lag_s_ = 1.0 / (profile.filter_q() * 2.0 * std::numbers::pi * profile.filter_cutoff_hz());
  if (!samples_csv.empty()) {
    std::vector<std::string> columns = {"t_s", "sequence"};
    for (const auto& c : channels_) columns.push_back(c.name + "_code");
    for (const auto& c : channels_) columns.push_back(c.name + "_" + c.unit);
    csv_ = CsvWriter(samples_csv, columns);
  }
}

void Receiver::add_truth(const hil::v1::RigStateBatch& batch, uint32_t index) {
  const int i = static_cast<int>(index);
  std::array<double, 1 + kRadioChannels> record;
  record[0] = static_cast<double>(batch.t_first_ns() + i * batch.sample_period_ns()) * 1e-9;
  for (size_t m = 0; m < channels_.size(); ++m) {
    auto& channel = channels_[m];
    double value = 0;
    if (channel.kind == hil::v1::CHANNEL_KIND_ACCELEROMETER) {
      value = batch.specific_force_m_s2(3 * i + channel.axis);
    } else if (channel.kind == hil::v1::CHANNEL_KIND_GYROSCOPE) {
      value = batch.angular_velocity_rad_s(3 * i + channel.axis) * kRadToDeg;
    } else {
      value = batch.temperature_c(i);
    }
    record[1 + m] = value;
    if (plot_) channel.truth_plot.add(record[0] + filter_lag_s_, value);
  }
  if (truth_.size() == 0) truth_first_t_s_ = record[0];
  truth_last_t_s_ = record[0];
  truth_.append(record);
}

void Receiver::on_radio(const hil::v1::RadioChunk& chunk) {
  decoder_.feed(std::span(reinterpret_cast<const uint8_t*>(chunk.data().data()), chunk.data().size()));
  on_packets();
}

void Receiver::finish() {
  decoder_.finish();
  on_packets();
  csv_.close();
}

std::vector<std::pair<AckPayload, int64_t>> Receiver::take_acks() {
  std::vector<std::pair<AckPayload, int64_t>> taken;
  taken.swap(acks_);
  return taken;
}

// The end-to-end check (docs/radio-protocol.md): a status packet carries the count and CRC-32 of the
// sample payloads the firmware enqueued since the previous one. An interval with a sequence gap or a
// reboot in it cannot be checked (a packet is missing, or the firmware's sum restarted); it is counted.
void Receiver::on_status(const DecodedPacket& packet, const StatusPayload& status) {
  ++status_packets_;
  const bool rebooted =
      !last_status_ || status.resets != last_status_->resets || packet.verdict == PacketVerdict::reboot;
  if (rebooted && (last_status_ || status.resets != 0)) reboots_.emplace_back(packet.device_time_us, status);
  if (e2e_clean_ && !gap_since_status_ && !rebooted) {
    ++e2e_checked_;
    if (status.sample_packets != e2e_packets_ || status.sample_crc32 != ~e2e_crc_state_) ++e2e_failed_;
  } else if (last_status_) {
    ++e2e_unverifiable_;
  }
  e2e_clean_ = true;
  e2e_crc_state_ = kRadioCrc32Init;
  e2e_packets_ = 0;
  gap_since_status_ = false;
  fault_flags_seen_ |= status.fault_flags;
  const uint16_t before = last_status_ ? last_status_->fault_flags : 0;
  if (const uint16_t raised = status.fault_flags & ~before; raised != 0) {
    fault_flags_raised_.emplace_back(packet.device_time_us, raised);
  }
  if (status.fault_flags != 0) ++status_with_faults_;
  last_status_ = status;
}

void Receiver::on_packets() {
  for (const DecodedPacket& packet : decoder_.take_packets()) {
    // Per packet, not per chunk fed: a chunk may hold a status packet and a gap after it, which belongs
    // to the next interval.
    if (packet.missing_before > 0) gap_since_status_ = true;
    if (packet.type == RadioPacketType::status) {
      if (auto status = parse_status(packet)) on_status(packet, *status);
      continue;
    }
    if (packet.type == RadioPacketType::ack) {
      ++ack_packets_;
      if (auto ack = parse_ack(packet)) {
        acks_.emplace_back(std::move(*ack), packet.device_time_us);
      } else {
        ++payload_rejected_;
      }
      continue;
    }
    // The firmware's end-to-end sum covers every sample payload it enqueued, a malformed one too.
    e2e_crc_state_ = radio_crc32_update(e2e_crc_state_, packet.payload);
    ++e2e_packets_;
    const auto samples = parse_samples(packet);
    if (!samples) {
      ++payload_rejected_;  // CRC-good but inconsistent: an encoder's fault, not the channel's
      continue;
    }
    ++sample_packets_;
    for (size_t s = 0; s < samples->scans.size(); ++s) {
      const double t_s = static_cast<double>(packet.device_time_us + static_cast<int64_t>(s) * samples->scan_period_us) * 1e-6;
      const auto& codes = samples->scans[s];
      // Exact as doubles: times below 2^53 µs, 12-bit codes.
      std::array<double, 1 + kRadioChannels> scan;
      scan[0] = static_cast<double>(packet.device_time_us + static_cast<int64_t>(s) * samples->scan_period_us);
      for (size_t m = 0; m < kRadioChannels; ++m) scan[1 + m] = codes[m];
      scans_.append(scan);
      if (csv_.is_open()) {
        csv_.add(t_s).add(static_cast<int64_t>(packet.sequence));
        for (uint16_t code : codes) csv_.add(static_cast<int64_t>(code));
      }
      for (size_t m = 0; m < channels_.size(); ++m) {
        const double value = display_value(m, codes[m]);
        if (plot_) channels_[m].decoded_plot.add(t_s, value);
        if (csv_.is_open()) csv_.add(value);
      }
      if (csv_.is_open()) csv_.end_row();
    }
  }
}

void Receiver::report(nlohmann::json& summary) const {
  // One pass over the scans for every channel; each channel's sums run in scan order, as they always did.
  struct Figures {
    double sum = 0, lo = 0, hi = 0, sum_sq = 0, max_abs = 0;
    size_t compared = 0;
  };
  std::vector<Figures> figures(channels_.size());
  bool first = true;
  for_each_scan([&](double, const double* decoded, const double* truth) {
    for (size_t m = 0; m < channels_.size(); ++m) {
      Figures& f = figures[m];
      const double v = decoded[m];
      if (first) f.lo = f.hi = v;
      f.sum += v;
      f.lo = std::min(f.lo, v);
      f.hi = std::max(f.hi, v);
      // Error against the truth delayed by the filter's lag, linearly interpolated on the truth grid.
      if (truth == nullptr) continue;
      const double e = v - truth[m];
      f.sum_sq += e * e;
      f.max_abs = std::max(f.max_abs, std::abs(e));
      ++f.compared;
    }
    first = false;
  });
  nlohmann::json channels = nlohmann::json::array();
  for (size_t m = 0; m < channels_.size(); ++m) {
    const auto& c = channels_[m];
    const Figures& f = figures[m];
    nlohmann::json entry = {{"name", c.name}, {"unit", c.unit}, {"samples", scans_.size()}};
    if (scans_.size() > 0) {
      entry["mean"] = f.sum / static_cast<double>(scans_.size());
      entry["min"] = f.lo;
      entry["max"] = f.hi;
    }
    if (f.compared > 0) {
      entry["rms_error"] = std::sqrt(f.sum_sq / static_cast<double>(f.compared));
      entry["max_error"] = f.max_abs;
      entry["compared_samples"] = f.compared;
    }
    entry["lsb"] = c.conversion.lsb_unit() * c.display_scale;
    channels.push_back(entry);
  }
  summary["channels"] = channels;
  summary["filter_lag_s"] = filter_lag_s_;
  summary["radio"]["sample_packets"] = sample_packets_;
  summary["radio"]["status_packets"] = status_packets_;
  summary["radio"]["ack_packets"] = ack_packets_;
  summary["radio"]["payload_rejected"] = payload_rejected_;
  summary["radio"]["end_to_end"] = {{"intervals_checked", e2e_checked_},
                                    {"intervals_failed", e2e_failed_},
                                    {"intervals_unverifiable", e2e_unverifiable_}};
  if (last_status_) summary["firmware_status"] = status_json(*last_status_);
  nlohmann::json reboots = nlohmann::json::array();
  for (const auto& [t_us, status] : reboots_) {
    reboots.push_back({{"first_status_t_s", static_cast<double>(t_us) * 1e-6},
                       {"resets", status.resets},
                       {"reset_cause", reset_cause_name(status.reset_cause)},
                       {"uptime_ms", status.uptime_ms}});
  }
  // Each flag's rising edges: the first status packet that carries it after one that did not.
  nlohmann::json raised = nlohmann::json::array();
  for (const auto& [t_us, bits] : fault_flags_raised_) {
    for (const auto& name : fault_flag_names(bits)) raised.push_back({{"flag", name}, {"t_s", static_cast<double>(t_us) * 1e-6}});
  }
  summary["status_stream"] = {{"fault_flags_seen", fault_flags_seen_},
                              {"fault_flags_seen_names", fault_flag_names(fault_flags_seen_)},
                              {"fault_flags_raised", raised},
                              {"status_packets_with_faults", status_with_faults_},
                              {"reboots", reboots}};
}

std::vector<std::string> Receiver::channel_names() const {
  std::vector<std::string> names;
  for (const auto& c : channels_) names.push_back(c.name);
  return names;
}

std::optional<size_t> Receiver::channel_index(const std::string& name) const {
  for (size_t m = 0; m < channels_.size(); ++m) {
    if (channels_[m].name == name) return m;
  }
  return std::nullopt;
}

void Receiver::for_each_scan(const std::function<void(double t_s, const double* decoded, const double* truth)>& visit) const {
  const size_t n = truth_.size();
  std::array<double, kRadioChannels> decoded{}, truth{};
  std::array<double, 1 + kRadioChannels> before{};
  size_t hint = 0;
  for (size_t k = 0; k < scans_.size(); ++k) {
    const double* scan = scans_.at(k);
    const double t_s = scan_t_s(scan);
    for (size_t m = 0; m < channels_.size(); ++m) decoded[m] = display_value(m, scan_code(scan, m));
    const double t = t_s - filter_lag_s_;
    if (n < 2 || t < truth_first_t_s_ || t > truth_last_t_s_) {
      visit(t_s, decoded.data(), nullptr);
      continue;
    }
    // The truth sample after t and the one before it (the grid's first and last cover the ends).
    const size_t j = std::min(truth_.upper_bound(t, 0, hint), n - 1);
    hint = j;
    const double* b = truth_.at(j - 1);
    std::copy(b, b + before.size(), before.begin());
    const double* after = truth_.at(j);
    const double u = (t - before[0]) / (after[0] - before[0]);
    for (size_t m = 0; m < channels_.size(); ++m) truth[m] = before[1 + m] + u * (after[1 + m] - before[1 + m]);
    visit(t_s, decoded.data(), truth.data());
  }
}

void Receiver::write_plot(const std::filesystem::path& file, const std::string& title) const {
  if (!plot_) throw std::logic_error("Receiver::write_plot: made without a plot");
  std::vector<PlotPanel> panels;
  for (const auto& c : channels_) {
    const std::string unit = c.unit == "m_s2" ? "m/s²" : c.unit == "deg_s" ? "deg/s" : "°C";
    panels.push_back({c.name + " [" + unit + "]",
                      {c.truth_plot.series("truth (delayed by the filter lag)", "#999999"),
                       c.decoded_plot.series("decoded from the radio", "#1f5fbf")}});
  }
  write_svg_plot(file, title, panels);
}

void Receiver::for_each_decoded_scan(const DecodedScanVisitor& visit) const {
  const size_t n = scans_.size();
  for (size_t k = 0; k < n; ++k) {
    const double* scan = scans_.at(k);
    const double t_s = scan_t_s(scan);
    Eigen::Vector3d gyro = Eigen::Vector3d::Zero(), acc = Eigen::Vector3d::Zero();
    double temperature_c = 0;
    for (size_t m = 0; m < channels_.size(); ++m) {
      const auto& c = channels_[m];
      const double value = display_value(m, scan_code(scan, m));
      if (c.kind == hil::v1::CHANNEL_KIND_ACCELEROMETER) {
        acc[c.axis] = value / c.display_scale;  // the display value back to SI
      } else if (c.kind == hil::v1::CHANNEL_KIND_GYROSCOPE) {
        gyro[c.axis] = value / c.display_scale;
      } else {
        temperature_c = value;
      }
    }
    visit(t_s, gyro, acc, temperature_c);
  }
}

DecodedImu Receiver::decoded_imu() const {
  DecodedImu imu;
  const size_t n = scans_.size();
  imu.t_s.reserve(n);
  imu.gyro_rad_s.reserve(n);
  imu.acc_m_s2.reserve(n);
  const bool thermal = std::any_of(channels_.begin(), channels_.end(), [](const Channel& c) {
    return c.kind != hil::v1::CHANNEL_KIND_ACCELEROMETER && c.kind != hil::v1::CHANNEL_KIND_GYROSCOPE;
  });
  if (thermal) imu.temperature_c.reserve(n);
  for_each_decoded_scan([&](double t_s, const Eigen::Vector3d& gyro, const Eigen::Vector3d& acc, double temperature_c) {
    imu.t_s.push_back(t_s);
    imu.gyro_rad_s.push_back(gyro);
    imu.acc_m_s2.push_back(acc);
    if (thermal) imu.temperature_c.push_back(temperature_c);
  });
  return imu;
}

std::string format_table(const nlohmann::json& s) {
  std::ostringstream out;
  auto num = [](const nlohmann::json& j, const char* key, int precision) {
    std::ostringstream v;
    if (j.contains(key)) v << std::setprecision(precision) << j[key].get<double>();
    else v << "-";
    return v.str();
  };
  out << "scenario " << s.value("scenario", "") << "  seed " << s.value("seed", 0) << "  transport "
      << s.value("transport", "") << "  status " << s.value("status", "") << "\n";
  out << std::fixed << std::setprecision(3) << "device time " << s.value("device_time_s", 0.0) << " s, wall "
      << s.value("wall_time_s", 0.0) << " s, " << std::setprecision(1) << s.value("realtime_factor", 0.0)
      << "x real time\n";
  if (s.contains("error")) out << "error: " << s["error"].value("what", "") << "\n";
  if (s.contains("warnings")) {
    for (const auto& w : s["warnings"]) out << "warning: " << w.get<std::string>() << "\n";
  }
  const auto& r = s["radio"];
  out << "radio: " << r.value("packets_sent", 0) << " packets sent, " << r.value("packets_received", 0)
      << " received, " << r.value("crc_rejected", 0) << " CRC rejects, " << r.value("sequence_gaps", 0)
      << " sequence gaps, " << r.value("bytes_sent", 0) << " bytes\n";
  if (s.contains("commands") && s.contains("status_stream") && s.contains("firmware_resets")) {
    const auto& c = s["commands"];
    const auto& st = s["status_stream"];
    if (c.value("sent", 0) > 0 || !s["firmware_resets"].empty() || st.value("fault_flags_seen", 0) != 0) {
      out << "firmware: " << c.value("sent", 0) << " commands sent, " << c.value("accepted", 0) << " accepted, "
          << c.value("rejected", 0) << " rejected, " << c.value("unanswered", 0) << " unanswered; "
          << s["firmware_resets"].size() << " resets; fault flags seen 0x" << std::hex << std::setw(4)
          << std::setfill('0') << st.value("fault_flags_seen", 0) << std::dec << std::setfill(' ') << "\n";
    }
  }
  out << "\n" << std::left << std::setw(8) << "channel" << std::setw(7) << "unit" << std::right << std::setw(11)
      << "mean" << std::setw(11) << "min" << std::setw(11) << "max" << std::setw(12) << "rms error" << std::setw(12)
      << "max error" << std::setw(10) << "lsb" << "\n";
  if (s.contains("channels")) {
    for (const auto& c : s["channels"]) {
      out << std::left << std::setw(8) << c.value("name", "") << std::setw(7) << c.value("unit", "") << std::right
          << std::setw(11) << num(c, "mean", 4) << std::setw(11) << num(c, "min", 4) << std::setw(11)
          << num(c, "max", 4) << std::setw(12) << num(c, "rms_error", 3) << std::setw(12) << num(c, "max_error", 3)
          << std::setw(10) << num(c, "lsb", 2) << "\n";
    }
  }
  out << "(errors against the truth delayed by the filter lag of " << std::setprecision(2)
      << s.value("filter_lag_s", 0.0) * 1e3 << " ms)\n";
  return out.str();
}

}  // namespace hil::harness
