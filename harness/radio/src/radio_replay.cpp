#include "hil/radio/radio_replay.hpp"

#include <fstream>

#include "hil/radio/receiver.hpp"
#include "hil/report/file_io.hpp"
#include "hil/report/output_folder.hpp"
#include "hil/radio/pcapng_reader.hpp"

namespace hil::harness {
namespace {

bool is_pcapng(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  return starts_as_pcapng(in);
}

hil::v1::RadioChunk chunk_of(int64_t t_ns, const char* data, size_t size) {
  hil::v1::RadioChunk chunk;
  chunk.set_t_first_byte_ns(t_ns);
  chunk.set_byte_period_ns(1);
  chunk.set_data(std::string(data, size));
  return chunk;
}

// The received uplink of a pcapng capture into the receiver, block by block; returns the blocks fed.
uint64_t feed_pcapng(const std::filesystem::path& capture, Receiver& receiver) {
  std::ifstream in(capture, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + capture.string());
  PcapngReader reader(in);
  std::optional<uint32_t> uplink_received;
  uint64_t blocks = 0;
  while (const auto packet = reader.next()) {
    if (!uplink_received) {
      for (uint32_t i = 0; i < reader.interfaces().size(); ++i) {
        if (reader.interfaces()[i].name == "uplink-received") uplink_received = i;
      }
    }
    if (!uplink_received || packet->interface_id != *uplink_received) continue;
    receiver.on_radio(chunk_of(packet->timestamp_ns, reinterpret_cast<const char*>(packet->data.data()), packet->data.size()));
    ++blocks;
  }
  // A damaged capture is bad input: refused, nothing written.
  if (!reader.damage().empty()) throw std::invalid_argument(capture.string() + ": " + reader.damage());
  if (!uplink_received) throw std::invalid_argument(capture.string() + ": no interface named uplink-received");
  return blocks;
}

void feed_raw(const std::filesystem::path& capture, Receiver& receiver) {
  std::ifstream in(capture, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + capture.string());
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    if (in.gcount() > 0) receiver.on_radio(chunk_of(0, buffer.data(), static_cast<size_t>(in.gcount())));
  }
  if (in.bad()) throw std::runtime_error("reading " + capture.string() + " failed");
}

}  // namespace

nlohmann::json replay_radio_capture(const std::filesystem::path& capture, const hil::v1::DeviceProfile& profile,
                                    const std::filesystem::path& out_dir, bool force) {
  const bool pcapng = is_pcapng(capture);
  OutputFolder folder(out_dir, force);
  Receiver receiver(profile, folder.enabled() ? folder.file("samples.csv") : std::filesystem::path());
  nlohmann::json summary = {{"replay_of", capture.string()},
                            {"capture_format", pcapng ? "pcapng, interface uplink-received" : "raw bytes (radio.bin)"},
                            {"device_profile", profile.name()}};
  if (pcapng) {
    summary["capture_blocks"] = feed_pcapng(capture, receiver);
  } else {
    feed_raw(capture, receiver);
  }
  receiver.finish();
  const RadioCounters& got = receiver.counters();
  // The names of a run's summary.json "radio" (docs/scenarios.md), for the figures the receiver alone knows.
  summary["radio"] = {{"packets_received", got.packets_ok},     {"crc_rejected", got.crc_rejected},
                      {"header_rejected", got.header_rejected}, {"sequence_gaps", got.sequence_gaps},
                      {"duplicates", got.duplicates},           {"bytes_received", got.bytes_in},
                      {"bytes_skipped", got.bytes_skipped}};
  receiver.report(summary);
  if (folder.enabled()) {
    write_file(folder.file("summary.json"), summary.dump(2) + "\n");
    folder.commit();
  }
  return summary;
}

}  // namespace hil::harness
