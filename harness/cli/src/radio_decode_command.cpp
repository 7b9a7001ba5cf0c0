// `hil radio decode FILE`: a radio.bin or a radio.pcapng decoded packet by packet, with the decoder's
// verdicts and counters (docs/radio-debugging.md). The `radio` group is made here too.
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "hil/radio/decoder.hpp"
#include "hil/radio/downlink.hpp"
#include "hil/radio/pcapng_reader.hpp"
#include "hil/radio/receiver.hpp"
#include "hil/report/file_io.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::cli {
namespace {

using namespace hil::harness;

struct DecodeArgs {
  std::string file, interface_name = "uplink-received", csv_file, profile = "paper", profiles_dir;
  bool json = false;
};

const char* type_name(std::uint8_t type) {
  switch (type) {
    case 1: return "samples";
    case 2: return "status";
    case 3: return "ack";
    default: return "unknown";
  }
}

// The payload's fields by their names in docs/radio-protocol.md; {} if the payload disagrees with itself.
nlohmann::json payload_fields(const DecodedPacket& packet) {
  switch (packet.type) {
    case RadioPacketType::samples:
      if (const auto s = parse_samples(packet)) {
        return {{"scan_count", s->scan_count}, {"scan_period_us", s->scan_period_us}, {"codes", s->scans}};
      }
      break;
    case RadioPacketType::status:
      if (const auto s = parse_status(packet)) {
        auto fields = status_json(*s);
        fields["boot_marker"] = (s->state & kRadioStatusStateBoot) != 0;
        return fields;
      }
      break;
    case RadioPacketType::ack:
      if (const auto a = parse_ack(packet)) {
        nlohmann::json fields = {{"command_sequence", a->command_sequence},
                                 {"command_type", a->command_type},
                                 {"status", ack_status_name(a->status)}};
        if (!a->data.empty()) {
          fields["nvm_offset"] = a->nvm_offset;
          fields["nvm_data"] = a->data;
        }
        return fields;
      }
      break;
  }
  return nlohmann::json::object();
}

// Where a packet's first byte came from in a capture: the block holding it.
struct BlockMark {
  std::uint64_t stream_offset = 0;
  std::uint64_t frame = 0;
  std::int64_t t_ns = 0;
};

class PacketPrinter {
 public:
  PacketPrinter(bool json, bool capture) : json_(json), capture_(capture) {}

  void mark_block(const BlockMark& mark) { marks_.push_back(mark); }

  void print(const DecodedPacket& packet) {
    // Packets come in stream order: blocks wholly before this packet are no longer needed.
    while (marks_.size() > 1 && marks_[1].stream_offset <= packet.stream_offset) marks_.erase(marks_.begin());
    nlohmann::json j = {{"offset", packet.stream_offset},
                        {"sequence", packet.sequence},
                        {"type", type_name(static_cast<std::uint8_t>(packet.type))},
                        {"length", packet.payload.size()},
                        {"device_time_us", packet.device_time_us},
                        {"crc", packet.verdict == PacketVerdict::crc_rejected ? "bad" : "ok"},
                        {"crc_received", packet.crc_received},
                        {"crc_computed", packet.crc_computed},
                        {"verdict", packet_verdict_name(packet.verdict)},
                        {"missing_before", packet.missing_before},
                        {"skipped_before", packet.skipped_before},
                        {"fields", payload_fields(packet)}};
    if (capture_ && !marks_.empty()) {
      j["frame"] = marks_.front().frame;
      j["capture_time_ns"] = marks_.front().t_ns;
    }
    if (json_) {
      std::cout << j.dump() << "\n";
      return;
    }
    std::ostringstream line;
    line << "offset " << packet.stream_offset;
    if (j.contains("frame")) {
      line << "  frame " << j["frame"].get<std::uint64_t>() << "  t " << std::fixed << std::setprecision(9)
           << static_cast<double>(j["capture_time_ns"].get<std::int64_t>()) * 1e-9 << " s";
    }
    line << "  seq " << packet.sequence << "  " << j["type"].get<std::string>() << "  device " << std::fixed
         << std::setprecision(6) << static_cast<double>(packet.device_time_us) * 1e-6 << " s  crc "
         << (packet.verdict == PacketVerdict::crc_rejected ? "BAD" : "ok") << std::hex << std::setfill('0')
         << " 0x" << std::setw(4) << packet.crc_received;
    if (packet.verdict == PacketVerdict::crc_rejected) line << " (computed 0x" << std::setw(4) << packet.crc_computed << ")";
    line << std::dec << std::setfill(' ') << "  " << packet_verdict_name(packet.verdict);
    if (packet.missing_before > 0) line << " (" << packet.missing_before << " missing)";
    if (packet.skipped_before > 0) line << "  resync after " << packet.skipped_before << " bytes";
    for (const auto& [key, value] : j["fields"].items()) line << "  " << key << "=" << value.dump();
    std::cout << line.str() << "\n";
  }

 private:
  bool json_, capture_;
  std::vector<BlockMark> marks_;
};

hil::v1::DeviceProfile profile_named(const DecodeArgs& args) {
  std::filesystem::path file = args.profile;
  if (!std::filesystem::exists(file)) file = profiles_or_default(args.profiles_dir) / (args.profile + ".yaml");
  if (!std::filesystem::exists(file)) throw UsageError("--profile: no profile '" + args.profile + "' (looked for " + file.string() + ")");
  return load_profile(file);
}

// Decodes the file into `decoder`, printing each packet, and feeds `receiver` (if any) the same bytes;
// returns the capture's damage ("" for a whole file).
std::string decode_stream(std::istream& in, bool is_pcapng, const DecodeArgs& args, RadioDecoder& decoder,
                          Receiver* receiver) {
  PacketPrinter printer(args.json, is_pcapng);
  auto feed = [&](const std::uint8_t* bytes, std::size_t size) {
    decoder.feed(std::span(bytes, size));
    for (const auto& packet : decoder.take_packets()) printer.print(packet);
    if (receiver) {
      hil::v1::RadioChunk chunk;
      chunk.set_data(std::string(reinterpret_cast<const char*>(bytes), size));
      receiver->on_radio(chunk);
    }
  };
  std::string damage;
  if (is_pcapng) {
    std::unique_ptr<PcapngReader> reader;
    try {
      reader = std::make_unique<PcapngReader>(in);
    } catch (const std::invalid_argument& e) {
      throw UsageError(args.file + ": " + e.what());
    }
    std::optional<std::uint32_t> interface_id;
    const auto find_interface = [&] {
      for (std::size_t i = 0; i < reader->interfaces().size(); ++i) {
        if (reader->interfaces()[i].name == args.interface_name) interface_id = static_cast<std::uint32_t>(i);
      }
    };
    std::uint64_t stream_offset = 0;
    while (auto packet = reader->next()) {
      if (!interface_id) find_interface();
      if (!interface_id) throw UsageError(args.file + ": --interface: no interface named '" + args.interface_name + "'");
      if (packet->interface_id != *interface_id) continue;
      printer.mark_block({stream_offset, packet->frame, packet->timestamp_ns});
      stream_offset += packet->data.size();
      feed(packet->data.data(), packet->data.size());
    }
    damage = reader->damage();
    if (!interface_id) find_interface();
    if (!interface_id && damage.empty()) {
      throw UsageError(args.file + ": --interface: no interface named '" + args.interface_name + "'");
    }
  } else {
    std::vector<std::uint8_t> buffer(1 << 16);
    while (in) {
      in.read(reinterpret_cast<char*>(buffer.data()), static_cast<std::streamsize>(buffer.size()));
      if (in.gcount() > 0) feed(buffer.data(), static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) throw std::runtime_error(args.file + ": read failed");
  }
  decoder.finish();
  for (const auto& packet : decoder.take_packets()) printer.print(packet);
  return damage;
}

int decode(const DecodeArgs& args) {
  std::ifstream in(args.file, std::ios::binary);
  if (!in) throw UsageError(args.file + ": cannot be read");
  const bool is_pcapng = hil::harness::starts_as_pcapng(in);
  // --csv: the samples converted as the run's receiver converts them, staged until the file is whole.
  RadioDecoder decoder(/*report_all=*/true);
  std::string damage;
  if (args.csv_file.empty()) {
    damage = decode_stream(in, is_pcapng, args, decoder, nullptr);
  } else {
    const hil::v1::DeviceProfile profile = profile_named(args);
    write_staged(args.csv_file, [&](const std::filesystem::path& staged) {
      Receiver receiver(profile, staged);
      damage = decode_stream(in, is_pcapng, args, decoder, &receiver);
      receiver.finish();
    });
  }

  const auto& c = decoder.counters();
  const nlohmann::json counters = {{"bytes_in", c.bytes_in},         {"packets_ok", c.packets_ok},
                                   {"crc_rejected", c.crc_rejected}, {"header_rejected", c.header_rejected},
                                   {"sequence_gaps", c.sequence_gaps}, {"duplicates", c.duplicates},
                                   {"bytes_skipped", c.bytes_skipped}, {"reboots", c.reboots}};
  if (args.json) {
    nlohmann::json end = {{"counters", counters}};
    if (!damage.empty()) end["damage"] = damage;
    std::cout << end.dump() << "\n";
  } else {
    std::cout << "counters:";
    for (const auto& [key, value] : counters.items()) std::cout << " " << key << "=" << value.dump();
    std::cout << "\n";
  }
  std::cout.flush();
  if (!std::cout) throw std::runtime_error("writing the decode to stdout failed");
  if (!damage.empty()) {
    std::cerr << "warning: " << args.file << ": " << damage << "; decoded as far as it goes\n";
    return kExitCriteriaFailed;
  }
  return 0;
}

}  // namespace

CLI::App* add_radio_command(CLI::App& hil) {
  CLI::App* radio = hil.add_subcommand("radio", "radio captures: decode (and more) a radio.bin or radio.pcapng");
  radio->require_subcommand(1);
  return radio;
}

Command add_radio_decode_command(CLI::App& radio) {
  auto args = std::make_shared<DecodeArgs>();
  CLI::App* p = radio.add_subcommand("decode", "decode a radio.bin or radio.pcapng packet by packet");
  p->add_option("file", args->file, "radio.bin (raw bytes) or radio.pcapng")->required();
  p->add_option("--interface", args->interface_name, "the pcapng interface to decode (default uplink-received)");
  p->add_flag("--json", args->json, "one JSON object per packet, the counters last");
  p->add_option("--csv", args->csv_file, "write the decoded samples to this CSV file (as samples.csv)");
  p->add_option("--profile", args->profile, "device profile (name or file) for --csv's units (default paper)");
  p->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  return {p, [args] { return decode(*args); }};
}

}  // namespace hil::cli
