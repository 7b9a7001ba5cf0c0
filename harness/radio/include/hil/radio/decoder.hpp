// PC side of the radio packet format v1 (docs/radio-protocol.md): a streaming decoder of the byte
// stream that comes out of the radio modem, and parsers of the two payload types.
//
// Written from the specification alone; it shares no code with the firmware's encoder, so that tests
// comparing the two check the specification and not one implementation against itself.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace hil::harness {

inline constexpr std::uint8_t kRadioSyncByte0 = 0xEB;
inline constexpr std::uint8_t kRadioSyncByte1 = 0x90;
inline constexpr std::uint8_t kRadioFormatVersion = 1;
inline constexpr std::size_t kRadioHeaderBytes = 10;  // sync .. device time
inline constexpr std::size_t kRadioCrcBytes = 2;
inline constexpr std::size_t kRadioMaxPacketBytes = kRadioHeaderBytes + 255 + kRadioCrcBytes;
inline constexpr std::size_t kRadioChannels = 7;       // acc x,y,z, gyro x,y,z, temperature
inline constexpr std::size_t kRadioStatusPayloadBytes = 47;
inline constexpr std::size_t kRadioAckBasePayloadBytes = 4;   // acknowledgement without data
inline constexpr std::size_t kRadioAckMaxPayloadBytes = 70;   // read-NVM acknowledgement with 64 bytes
inline constexpr std::size_t kRadioMaxScansPerPacket = 24;  // the largest that fits 255 payload bytes

enum class RadioPacketType : std::uint8_t { samples = 1, status = 2, ack = 3 };

// Payload bytes of a sample packet with scan_count scans: 3 + ceil(7 * scan_count * 12 / 8).
constexpr std::size_t radio_sample_payload_bytes(std::size_t scan_count) {
  return 3 + (scan_count * kRadioChannels * 3 + 1) / 2;
}

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0); pass a previous result as
// crc to continue over more bytes.
std::uint16_t radio_crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

// CRC-32 (IEEE 802.3 / zlib: reflected 0xEDB88320, init and xorout 0xFFFFFFFF) of the status packet's
// end-to-end check. Continue with radio_crc32_update from kRadioCrc32Init, finish with ~state.
inline constexpr std::uint32_t kRadioCrc32Init = 0xFFFFFFFFu;
std::uint32_t radio_crc32_update(std::uint32_t state, std::span<const std::uint8_t> bytes);

// What the decoder made of a packet's sequence number (docs/radio-protocol.md, "Sequence numbers").
enum class PacketVerdict : std::uint8_t {
  first,         // the first accepted packet: it anchors the sequence
  next,          // the number after the previous accepted one
  gap,           // missing_before numbers were skipped
  duplicate,     // the same number as the previous accepted packet: not delivered unless reported
  old,           // behind the previous accepted packet: not delivered unless reported
  reboot,        // a boot marker (or a status packet showing a new boot): a new boot starts here
  crc_rejected,  // a candidate whose CRC did not match (reported only by a decoder that reports all)
};
const char* packet_verdict_name(PacketVerdict verdict);

// Status packet state bit 1: the boot marker, set only on the status packet a boot sends first.
inline constexpr std::uint8_t kRadioStatusStateTransmitting = 0x01;
inline constexpr std::uint8_t kRadioStatusStateBoot = 0x02;

struct DecodedPacket {
  RadioPacketType type = RadioPacketType::samples;
  std::uint16_t sequence = 0;
  std::int64_t device_time_us = 0;   // unwrapped: continues past 2^32 us instead of wrapping
  std::vector<std::uint8_t> payload;  // the N payload bytes
  std::uint64_t stream_offset = 0;    // offset of the packet's first sync byte in the fed stream
  PacketVerdict verdict = PacketVerdict::first;
  std::uint32_t missing_before = 0;   // gap or reboot: sequence numbers missing before this packet
  std::uint64_t skipped_before = 0;   // bytes skipped since the previous accepted packet (a resync)
  std::uint16_t crc_received = 0;     // the packet's CRC field
  std::uint16_t crc_computed = 0;     // equal to crc_received unless the verdict is crc_rejected

  bool operator==(const DecodedPacket&) const = default;
};

// Invariant after finish(): bytes_in = (bytes of accepted packets, duplicates included) + bytes_skipped.
struct RadioCounters {
  std::uint64_t bytes_in = 0;         // every byte fed
  std::uint64_t packets_ok = 0;       // CRC-valid packets delivered by take_packets()
  std::uint64_t crc_rejected = 0;     // a well-formed header whose CRC did not match
  std::uint64_t header_rejected = 0;  // sync found, but bad version, type or length for the type
  std::uint64_t sequence_gaps = 0;    // sequence numbers missing between accepted packets
  std::uint64_t duplicates = 0;       // CRC-valid packets repeating or older than the last accepted
  std::uint64_t bytes_skipped = 0;    // bytes not part of a CRC-valid packet (sync hunting, finish())
  std::uint64_t reboots = 0;          // boots recognised in the stream (boot markers, status packets)
  std::uint64_t missing_at_end = 0;   // sent after the last accepted packet (count_missing_at_end)

  bool operator==(const RadioCounters&) const = default;
};

// A streaming decoder: bytes go in in chunks of any size, packets come out in stream order.
// feed() is O(bytes) and allocates only when its buffer or the packet list grows, and once per packet.
class RadioDecoder {
 public:
  // report_all: take_packets() also returns duplicates, old packets and CRC-rejected candidates (with
  // their verdicts), for tools that list a capture; the counters are the same either way.
  explicit RadioDecoder(bool report_all = false);

  // Takes the next bytes of the stream; every complete packet in it is decoded now.
  void feed(std::span<const std::uint8_t> bytes);

  // End of stream: a packet still incomplete is rejected, packets after a false sync inside it are
  // still found, and the bytes left over are counted in bytes_skipped. Feeding may go on afterwards.
  void finish();

  // Packets decoded since the last call, in stream order. Duplicates are counted, not delivered.
  std::vector<DecodedPacket> take_packets();

  const RadioCounters& counters() const { return counters_; }

  // The sender's last sequence number, known only to whoever saw the sender's side (the firmware's own
  // output, its last status packet): the numbers after the last accepted packet up to it are counted in
  // missing_at_end (replacing any earlier call's count). Nothing accepted yet: last_sequence + 1 missing.
  void count_missing_at_end(std::uint16_t last_sequence_sent);

  // The sequence number of the last accepted packet, if any.
  std::optional<std::uint16_t> last_sequence() const;

 private:
  enum class Step { consumed, need_more_bytes };
  Step decode_at_read_position(bool end_of_stream);
  void skip_bytes(std::size_t count);
  void accept(std::size_t packet_bytes);
  void report_crc_rejected(std::size_t packet_bytes, std::uint16_t computed_crc);
  bool starts_a_boot(const std::uint8_t* packet) const;
  void decode_buffered(bool end_of_stream);

  std::vector<std::uint8_t> buffer_;  // bytes not yet decided on start at read_index_
  std::size_t read_index_ = 0;
  std::uint64_t buffer_stream_offset_ = 0;  // stream offset of buffer_[0]
  std::vector<DecodedPacket> packets_;
  RadioCounters counters_;

  bool have_previous_ = false;          // an accepted packet anchors sequence and time
  std::uint16_t previous_sequence_ = 0;
  std::uint32_t previous_time_raw_us_ = 0;
  std::int64_t previous_time_us_ = 0;
  bool report_all_ = false;
  std::uint64_t skipped_at_previous_accept_ = 0;  // bytes_skipped when the last packet was accepted
  bool have_status_ = false;  // the last accepted status packet's boot identity, for reboot recognition
  std::uint32_t previous_uptime_ms_ = 0;
  std::uint16_t previous_resets_ = 0;
};

struct SamplePayload {
  std::uint8_t scan_count = 0;
  std::uint16_t scan_period_us = 0;
  // Codes in mux order; scan i was taken at device_time_us + i * scan_period_us.
  std::vector<std::array<std::uint16_t, kRadioChannels>> scans;

  bool operator==(const SamplePayload&) const = default;
};

struct StatusPayload {
  std::uint32_t packets_sent = 0;   // packets the firmware enqueued before this one
  std::uint32_t tx_overflows = 0;   // packets dropped whole in the firmware: its transmit queue was full
  std::uint32_t adc_overruns = 0;   // scans lost or flagged overrun in the firmware
  std::uint16_t fault_flags = 0;    // docs/radio-protocol.md, "Fault flags"
  std::uint16_t last_temperature_code = 0;
  std::uint8_t firmware_version_major = 0;
  std::uint8_t firmware_version_minor = 0;
  std::uint32_t uptime_ms = 0;      // since the firmware's last boot
  std::uint16_t battery_mv = 0;     // 0: not measured
  std::uint32_t commands_received = 0;
  std::uint32_t commands_rejected = 0;
  std::uint16_t resets = 0;         // warm resets since power-up
  std::uint8_t reset_cause = 0;     // 0 power-up, 1 watchdog, 2 software
  std::uint8_t state = 0;           // bit 0: sample packets on
  std::uint16_t scan_period_us = 0;
  std::array<std::uint8_t, 3> dac_codes{};
  std::uint16_t sample_packets = 0; // sample packets enqueued since the previous status packet
  std::uint32_t sample_crc32 = 0;   // CRC-32 of their payloads, in order

  bool operator==(const StatusPayload&) const = default;
};

// nullopt if the packet is not of that type or its payload disagrees with itself (a scan count that
// does not match the length).
std::optional<SamplePayload> parse_samples(const DecodedPacket& packet);
std::optional<StatusPayload> parse_status(const DecodedPacket& packet);

// Acknowledgement of a command (uplink type 3).
struct AckPayload {
  std::uint16_t command_sequence = 0;
  std::uint8_t command_type = 0;
  std::uint8_t status = 0;            // 0 OK, 1 unknown, 2 bad length, 3 bad argument, 4 refused, 5 NVM, 6 HAL
  std::uint16_t nvm_offset = 0;       // read NVM, status 0
  std::vector<std::uint8_t> data;     // read NVM, status 0: the bytes read

  bool operator==(const AckPayload&) const = default;
};
std::optional<AckPayload> parse_ack(const DecodedPacket& packet);

// ---- Downlink (PC -> device), docs/radio-protocol.md "Downlink". ----
inline constexpr std::uint8_t kCommandSyncByte0 = 0x14;
inline constexpr std::uint8_t kCommandSyncByte1 = 0x6F;
inline constexpr std::size_t kCommandMaxPayloadBytes = 66;
enum class CommandType : std::uint8_t {
  start = 0x8,
  stop = 0x9,
  set_scan_period = 0xA,
  read_nvm = 0xB,
  write_nvm = 0xC,
  reset = 0xD,
  watchdog_test = 0xE,
};
// A command packet: sync, version/type, N, sequence, payload, CRC-16 (8 + N bytes). Throws
// std::invalid_argument for a payload longer than 66 bytes.
std::vector<std::uint8_t> encode_command(std::uint8_t type, std::uint16_t sequence,
                                         std::span<const std::uint8_t> payload);

}  // namespace hil::harness
