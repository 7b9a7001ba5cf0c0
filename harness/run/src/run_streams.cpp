#include "hil/run/run_streams.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include "hil/radio/decoder.hpp"
#include "hil/report/file_io.hpp"

namespace hil::harness {
namespace {

const std::vector<std::string> kCodeFields = {"scan_period_us", "acc_x_code", "acc_y_code", "acc_z_code", "gyro_x_code",
                                              "gyro_y_code", "gyro_z_code", "temp_code"};

void read_radio(const std::filesystem::path& file, Stream& radio, Stream& scans, Stream& status, Stream& acks) {
  if (!std::filesystem::exists(file)) return;
  const std::string bytes = read_file(file);
  RadioDecoder decoder;
  decoder.feed(std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  decoder.finish();
  for (const DecodedPacket& p : decoder.take_packets()) {
    const double t_s = static_cast<double>(p.device_time_us) * 1e-6;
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
      status.records.push_back({t_s, p.sequence,
                                {double(st->packets_sent), double(st->tx_overflows), double(st->adc_overruns),
                                 double(st->fault_flags), double(st->last_temperature_code),
                                 double(st->firmware_version_major), double(st->firmware_version_minor),
                                 double(st->uptime_ms), double(st->battery_mv), double(st->commands_received),
                                 double(st->commands_rejected), double(st->resets), double(st->reset_cause),
                                 double(st->state), double(st->scan_period_us), double(st->dac_codes[0]),
                                 double(st->dac_codes[1]), double(st->dac_codes[2]), double(st->sample_packets),
                                 double(st->sample_crc32)}});
    } else if (const auto ack = parse_ack(p)) {
      StreamRecord r{t_s, p.sequence, {double(ack->command_sequence), double(ack->command_type), double(ack->status),
                                       double(ack->nvm_offset), double(ack->data.size())}};
      acks.records.push_back(std::move(r));
    }
  }
}

}  // namespace

void read_csv_stream(const std::filesystem::path& file, Stream& stream) {
  if (!std::filesystem::exists(file)) return;
  std::istringstream in(read_file(file));
  std::string line;
  if (!std::getline(in, line)) return;
  std::istringstream header(line);
  for (std::string field; std::getline(header, field, ',');) stream.fields.push_back(field);
  if (stream.fields.empty()) throw std::runtime_error(file.string() + ":1: no header");
  stream.fields.erase(stream.fields.begin());  // the time is the record's own
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    StreamRecord r;
    std::istringstream cells(line);
    std::string cell;
    bool first = true;
    while (std::getline(cells, cell, ',')) {
      char* end = nullptr;
      const double x = cell.empty() ? std::nan("") : std::strtod(cell.c_str(), &end);
      if (!cell.empty() && *end != '\0') {
        throw std::runtime_error(file.string() + ":" + std::to_string(line_number) + ": not a number: '" + cell + "'");
      }
      if (first) {
        r.t_s = x;
        first = false;
      } else {
        r.values.push_back(x);
      }
    }
    if (r.values.size() != stream.fields.size()) {
      throw std::runtime_error(file.string() + ":" + std::to_string(line_number) + ": " + std::to_string(r.values.size() + 1) +
                               " columns, the header has " + std::to_string(stream.fields.size() + 1));
    }
    stream.records.push_back(std::move(r));
  }
}

std::vector<Stream> read_run_streams(const std::filesystem::path& run_dir) {
  Stream radio{"radio", {}, {}}, scans{"scans", kCodeFields, {}},
      status{"status",
             {"packets_sent", "tx_overflows", "adc_overruns", "fault_flags", "last_temperature_code",
              "firmware_version_major", "firmware_version_minor", "uptime_ms", "battery_mv", "commands_received",
              "commands_rejected", "resets", "reset_cause", "state", "scan_period_us", "dac_code_0", "dac_code_1",
              "dac_code_2", "sample_packets", "sample_crc32"},
             {}},
      acks{"acks", {"command_sequence", "command_type", "status", "nvm_offset", "data_bytes"}, {}},
      truth{"truth", {}, {}}, pose{"pose", {}, {}};
  read_radio(run_dir / "radio.bin", radio, scans, status, acks);
  read_csv_stream(run_dir / "truth.csv", truth);
  read_csv_stream(run_dir / "pose.csv", pose);
  return {radio, scans, status, acks, truth, pose};
}

}  // namespace hil::harness
