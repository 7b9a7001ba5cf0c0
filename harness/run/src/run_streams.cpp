#include "hil/run/run_streams.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string_view>

#include "hil/radio/decoder.hpp"
#include "hil/report/file_io.hpp"

namespace hil::harness {
namespace {

const std::vector<std::string> kCodeFields = {"scan_period_us", "acc_x_code", "acc_y_code", "acc_z_code", "gyro_x_code",
                                              "gyro_y_code", "gyro_z_code", "temp_code"};

StreamRecord status_record(double t_s, int64_t sequence, const StatusPayload& st) {
  return {t_s, sequence,
          {double(st.packets_sent), double(st.tx_overflows), double(st.adc_overruns), double(st.fault_flags),
           double(st.last_temperature_code), double(st.firmware_version_major), double(st.firmware_version_minor),
           double(st.uptime_ms), double(st.battery_mv), double(st.commands_received), double(st.commands_rejected),
           double(st.resets), double(st.reset_cause), double(st.state), double(st.scan_period_us), double(st.dac_codes[0]),
           double(st.dac_codes[1]), double(st.dac_codes[2]), double(st.sample_packets), double(st.sample_crc32)}};
}

StreamRecord ack_record(double t_s, int64_t sequence, const AckPayload& ack) {
  return {t_s, sequence, {double(ack.command_sequence), double(ack.command_type), double(ack.status),
                          double(ack.nvm_offset), double(ack.data.size())}};
}

// radio.bin's streams; without `packets` only status and acks (radio and scans stay empty).
void read_radio(const std::filesystem::path& file, bool packets, Stream& radio, Stream& scans, Stream& status, Stream& acks) {
  if (!std::filesystem::exists(file)) return;
  const std::string bytes = read_file(file);
  RadioDecoder decoder;
  decoder.feed(std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  decoder.finish();
  for (const DecodedPacket& p : decoder.take_packets()) {
    const double t_s = static_cast<double>(p.device_time_us) * 1e-6;
    if (!packets) {
      if (const auto st = parse_status(p)) {
        status.records.push_back(status_record(t_s, p.sequence, *st));
      } else if (const auto ack = parse_ack(p)) {
        acks.records.push_back(ack_record(t_s, p.sequence, *ack));
      }
      continue;
    }
    StreamRecord packet{t_s, p.sequence, {}};
    const size_t size = kRadioHeaderBytes + p.payload.size() + kRadioCrcBytes;
    for (size_t i = 0; i < size && p.stream_offset + i < bytes.size(); ++i) {
      packet.values.push_back(static_cast<uint8_t>(bytes[p.stream_offset + i]));
    }
    radio.records.push_back(std::move(packet));
    if (const auto s = parse_samples(p)) {
      for (size_t k = 0; k < s->scans.size(); ++k) {
        StreamRecord scan{static_cast<double>(p.device_time_us + static_cast<int64_t>(k) * s->scan_period_us) * 1e-6, p.sequence, {}};
        scan.values.push_back(s->scan_period_us);
        for (uint16_t code : s->scans[k]) scan.values.push_back(code);
        scans.records.push_back(std::move(scan));
      }
    } else if (const auto st = parse_status(p)) {
      status.records.push_back(status_record(t_s, p.sequence, *st));
    } else if (const auto ack = parse_ack(p)) {
      acks.records.push_back(ack_record(t_s, p.sequence, *ack));
    }
  }
}

// The next line of `text` from `at` (without its '\n'), advancing `at` past it; false at the end.
bool next_line(std::string_view text, size_t& at, std::string_view& line) {
  if (at >= text.size()) return false;
  const size_t end = std::min(text.find('\n', at), text.size());
  line = text.substr(at, end - at);
  at = end + 1;
  return true;
}

// One cell as strtod reads it (the whole cell, or it is not a number). from_chars is tried first: both
// round correctly, so they give the same bits, and it needs no copy; what it does not take (a leading
// '+' or blank, a hexadecimal number) goes to strtod, so that the same cells are accepted as before.
std::optional<double> parse_cell(std::string_view cell) {
  if (cell.empty()) return std::nan("");
  double x = 0;
  const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  if (error == std::errc() && end == cell.data() + cell.size()) return x;
  const std::string copy(cell);
  char* copy_end = nullptr;
  x = std::strtod(copy.c_str(), &copy_end);
  if (*copy_end != '\0') return std::nullopt;
  return x;
}

// Calls `visit` with each comma-separated cell of `line`, as getline(…, ',') splits it: a trailing comma
// ends the last cell and opens no empty one; an empty line has no cell.
template <typename Visit>
void for_each_cell(std::string_view line, Visit&& visit) {
  for (size_t from = 0; from < line.size();) {
    const size_t comma = std::min(line.find(',', from), line.size());
    visit(line.substr(from, comma - from));
    from = comma + 1;
  }
}

}  // namespace

void read_csv_stream(const std::filesystem::path& file, Stream& stream) {
  if (!std::filesystem::exists(file)) return;
  const std::string text = read_file(file);
  size_t at = 0;
  std::string_view line;
  if (!next_line(text, at, line)) return;
  for_each_cell(line, [&](std::string_view field) { stream.fields.emplace_back(field); });
  if (stream.fields.empty()) throw std::runtime_error(file.string() + ":1: no header");
  stream.fields.erase(stream.fields.begin());  // the time is the record's own
  stream.records.reserve(stream.records.size() + static_cast<size_t>(std::count(text.begin() + static_cast<std::ptrdiff_t>(at), text.end(), '\n')) + 1);
  int line_number = 1;
  while (next_line(text, at, line)) {
    ++line_number;
    StreamRecord r;
    r.values.reserve(stream.fields.size());
    bool first = true;
    for_each_cell(line, [&](std::string_view cell) {
      const auto x = parse_cell(cell);
      if (!x) {
        throw std::runtime_error(file.string() + ":" + std::to_string(line_number) + ": not a number: '" +
                                 std::string(cell) + "'");
      }
      if (first) {
        r.t_s = *x;
        first = false;
      } else {
        r.values.push_back(*x);
      }
    });
    if (r.values.size() != stream.fields.size()) {
      throw std::runtime_error(file.string() + ":" + std::to_string(line_number) + ": " + std::to_string(r.values.size() + 1) +
                               " columns, the header has " + std::to_string(stream.fields.size() + 1));
    }
    stream.records.push_back(std::move(r));
  }
}

std::vector<Stream> read_run_streams(const std::filesystem::path& run_dir) { return read_run_streams(run_dir, {}); }

std::vector<Stream> read_run_streams(const std::filesystem::path& run_dir, const RunStreamFiles& files) {
  Stream radio{"radio", {}, {}}, scans{"scans", kCodeFields, {}},
      status{"status",
             {"packets_sent", "tx_overflows", "adc_overruns", "fault_flags", "last_temperature_code",
              "firmware_version_major", "firmware_version_minor", "uptime_ms", "battery_mv", "commands_received",
              "commands_rejected", "resets", "reset_cause", "state", "scan_period_us", "dac_code_0", "dac_code_1",
              "dac_code_2", "sample_packets", "sample_crc32"},
             {}},
      acks{"acks", {"command_sequence", "command_type", "status", "nvm_offset", "data_bytes"}, {}},
      truth{"truth", {}, {}}, pose{"pose", {}, {}};
  if (files.radio) read_radio(run_dir / "radio.bin", files.packets, radio, scans, status, acks);
  if (files.truth) read_csv_stream(run_dir / "truth.csv", truth);
  if (files.pose) read_csv_stream(run_dir / "pose.csv", pose);
  // Moved, not copied: a 60-s run's streams are megabytes of records.
  std::vector<Stream> streams;
  streams.reserve(6);
  for (Stream* s : {&radio, &scans, &status, &acks, &truth, &pose}) streams.push_back(std::move(*s));
  return streams;
}

}  // namespace hil::harness
