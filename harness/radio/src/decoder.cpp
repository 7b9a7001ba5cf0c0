#include "hil/radio/decoder.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace hil::harness {
namespace {

constexpr std::array<std::uint16_t, 256> make_crc16_table() {
  std::array<std::uint16_t, 256> table{};
  for (unsigned byte = 0; byte < 256; ++byte) {
    unsigned crc = byte << 8;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u) ? ((crc << 1) ^ 0x1021u) : (crc << 1);
    }
    table[byte] = static_cast<std::uint16_t>(crc);
  }
  return table;
}
constexpr auto kCrc16Table = make_crc16_table();

// Scan count that a sample payload of N bytes must carry, or 0 if no scan count gives N bytes.
constexpr std::array<std::uint8_t, 256> make_scan_count_by_sample_length() {
  std::array<std::uint8_t, 256> scan_count{};
  for (std::size_t k = 1; k <= kRadioMaxScansPerPacket; ++k) {
    scan_count[radio_sample_payload_bytes(k)] = static_cast<std::uint8_t>(k);
  }
  return scan_count;
}
constexpr auto kScanCountBySampleLength = make_scan_count_by_sample_length();

constexpr std::uint16_t get_u16_le(const std::uint8_t* bytes) {
  return static_cast<std::uint16_t>(bytes[0] | (bytes[1] << 8));
}
constexpr std::uint32_t get_u32_le(const std::uint8_t* bytes) {
  return static_cast<std::uint32_t>(bytes[0]) | (static_cast<std::uint32_t>(bytes[1]) << 8) |
         (static_cast<std::uint32_t>(bytes[2]) << 16) | (static_cast<std::uint32_t>(bytes[3]) << 24);
}

// The per-type length check: a header that fails it is rejected before waiting for the packet.
constexpr bool header_is_plausible(std::uint8_t version_type, std::uint8_t payload_bytes) {
  if ((version_type >> 4) != kRadioFormatVersion) {
    return false;
  }
  switch (version_type & 0x0F) {
    case static_cast<unsigned>(RadioPacketType::samples):
      return kScanCountBySampleLength[payload_bytes] != 0;
    case static_cast<unsigned>(RadioPacketType::status):
      return payload_bytes == kRadioStatusPayloadBytes;
    case static_cast<unsigned>(RadioPacketType::ack):
      return payload_bytes == kRadioAckBasePayloadBytes ||
             (payload_bytes >= kRadioAckBasePayloadBytes + 3 && payload_bytes <= kRadioAckMaxPayloadBytes);
    default:
      return false;
  }
}

// Sequence numbers more than half the 16-bit space behind the last one are old, not far ahead.
constexpr std::uint16_t kMaxForwardSequenceStep = 32768;

}  // namespace

std::uint16_t radio_crc16(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (std::uint8_t byte : bytes) {
    crc = static_cast<std::uint16_t>((crc << 8) ^ kCrc16Table[((crc >> 8) ^ byte) & 0xFF]);
  }
  return crc;
}

namespace {
constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t byte = 0; byte < 256; ++byte) {
    std::uint32_t crc = byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
    table[byte] = crc;
  }
  return table;
}
constexpr auto kCrc32Table = make_crc32_table();
}  // namespace

std::uint32_t radio_crc32_update(std::uint32_t state, std::span<const std::uint8_t> bytes) {
  for (std::uint8_t byte : bytes) state = (state >> 8) ^ kCrc32Table[(state ^ byte) & 0xFFu];
  return state;
}

const char* packet_verdict_name(PacketVerdict verdict) {
  switch (verdict) {
    case PacketVerdict::first: return "first";
    case PacketVerdict::next: return "next";
    case PacketVerdict::gap: return "gap";
    case PacketVerdict::duplicate: return "duplicate";
    case PacketVerdict::old: return "old";
    case PacketVerdict::reboot: return "reboot";
    case PacketVerdict::crc_rejected: return "crc_rejected";
  }
  return "unknown";
}

RadioDecoder::RadioDecoder(bool report_all) : report_all_(report_all) { buffer_.reserve(4 * kRadioMaxPacketBytes); }

void RadioDecoder::count_missing_at_end(std::uint16_t last_sequence_sent) {
  if (!have_previous_) return;
  const auto step = static_cast<std::uint16_t>(last_sequence_sent - previous_sequence_);
  counters_.missing_at_end = step <= kMaxForwardSequenceStep ? step : 0;
}

std::optional<std::uint16_t> RadioDecoder::last_sequence() const {
  if (!have_previous_) return std::nullopt;
  return previous_sequence_;
}

void RadioDecoder::feed(std::span<const std::uint8_t> bytes) {
  counters_.bytes_in += bytes.size();
  // Compact only once the decided prefix is at least half the buffer: amortised O(1) per byte even
  // when the stream arrives one byte at a time.
  if (read_index_ > 0 && read_index_ >= buffer_.size() / 2) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(read_index_));
    buffer_stream_offset_ += read_index_;
    read_index_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  decode_buffered(false);
}

void RadioDecoder::finish() { decode_buffered(true); }

std::vector<DecodedPacket> RadioDecoder::take_packets() {
  std::vector<DecodedPacket> taken;
  taken.swap(packets_);
  return taken;
}

void RadioDecoder::decode_buffered(bool end_of_stream) {
  while (decode_at_read_position(end_of_stream) == Step::consumed) {
  }
  if (read_index_ == buffer_.size()) {
    buffer_stream_offset_ += read_index_;
    buffer_.clear();
    read_index_ = 0;
  }
}

void RadioDecoder::skip_bytes(std::size_t count) {
  counters_.bytes_skipped += count;
  read_index_ += count;
}

// Decides on the bytes at the read position: skip garbage up to the next sync candidate, reject a
// candidate (then hunt again from its second byte, never from after its claimed length: the length
// byte of a corrupted header cannot be trusted), or accept a packet.
RadioDecoder::Step RadioDecoder::decode_at_read_position(bool end_of_stream) {
  const std::size_t available = buffer_.size() - read_index_;
  if (available == 0) {
    return Step::need_more_bytes;
  }
  const std::uint8_t* bytes = buffer_.data() + read_index_;
  if (bytes[0] != kRadioSyncByte0) {
    const void* next_sync = std::memchr(bytes + 1, kRadioSyncByte0, available - 1);
    skip_bytes(next_sync ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(next_sync) - bytes)
                         : available);
    return Step::consumed;
  }
  // A candidate that the end of the stream cut short is garbage: hunt on inside it.
  const auto wait_or_give_up = [&] {
    if (!end_of_stream) {
      return Step::need_more_bytes;
    }
    skip_bytes(1);
    return Step::consumed;
  };
  if (available < 2) {
    return wait_or_give_up();
  }
  if (bytes[1] != kRadioSyncByte1) {
    skip_bytes(1);
    return Step::consumed;
  }
  if (available < 4) {
    return wait_or_give_up();
  }
  const std::uint8_t payload_bytes = bytes[3];
  if (!header_is_plausible(bytes[2], payload_bytes)) {
    ++counters_.header_rejected;
    skip_bytes(1);
    return Step::consumed;
  }
  const std::size_t packet_bytes = kRadioHeaderBytes + payload_bytes + kRadioCrcBytes;
  if (available < packet_bytes) {
    return wait_or_give_up();
  }
  const std::uint16_t computed_crc =
      radio_crc16(std::span<const std::uint8_t>(bytes + 2, kRadioHeaderBytes - 2 + payload_bytes));
  if (computed_crc != get_u16_le(bytes + kRadioHeaderBytes + payload_bytes)) {
    ++counters_.crc_rejected;
    if (report_all_) report_crc_rejected(packet_bytes, computed_crc);
    skip_bytes(1);
    return Step::consumed;
  }
  accept(packet_bytes);
  return Step::consumed;
}

// A candidate's fields as they arrived, for a decoder that reports everything: the header and the
// payload may be the corrupted ones.
void RadioDecoder::report_crc_rejected(std::size_t packet_bytes, std::uint16_t computed_crc) {
  const std::uint8_t* bytes = buffer_.data() + read_index_;
  DecodedPacket& packet = packets_.emplace_back();
  packet.type = static_cast<RadioPacketType>(bytes[2] & 0x0F);
  packet.sequence = get_u16_le(bytes + 4);
  packet.device_time_us = get_u32_le(bytes + 6);
  packet.payload.assign(bytes + kRadioHeaderBytes, bytes + packet_bytes - kRadioCrcBytes);
  packet.stream_offset = buffer_stream_offset_ + read_index_;
  packet.verdict = PacketVerdict::crc_rejected;
  packet.skipped_before = counters_.bytes_skipped - skipped_at_previous_accept_;
  packet.crc_received = get_u16_le(bytes + packet_bytes - kRadioCrcBytes);
  packet.crc_computed = computed_crc;
}

// A status packet that carries the boot marker, or whose reset count or uptime shows that the firmware
// booted since the previous status packet (the marker itself was lost).
bool RadioDecoder::starts_a_boot(const std::uint8_t* packet) const {
  if ((packet[2] & 0x0F) != static_cast<unsigned>(RadioPacketType::status)) return false;
  const std::uint8_t* payload = packet + kRadioHeaderBytes;
  if ((payload[35] & kRadioStatusStateBoot) != 0) return true;
  return have_status_ && (get_u16_le(payload + 32) != previous_resets_ || get_u32_le(payload + 18) < previous_uptime_ms_);
}

void RadioDecoder::accept(std::size_t packet_bytes) {
  const std::uint8_t* bytes = buffer_.data() + read_index_;
  DecodedPacket packet;
  packet.type = static_cast<RadioPacketType>(bytes[2] & 0x0F);
  packet.sequence = get_u16_le(bytes + 4);
  const std::uint32_t time_raw_us = get_u32_le(bytes + 6);
  packet.stream_offset = buffer_stream_offset_ + read_index_;
  packet.payload.assign(bytes + kRadioHeaderBytes, bytes + packet_bytes - kRadioCrcBytes);
  packet.skipped_before = counters_.bytes_skipped - skipped_at_previous_accept_;
  packet.crc_received = packet.crc_computed = get_u16_le(bytes + packet_bytes - kRadioCrcBytes);
  const bool boot = starts_a_boot(bytes);
  read_index_ += packet_bytes;
  skipped_at_previous_accept_ = counters_.bytes_skipped;

  std::int64_t time_us = time_raw_us;
  if (have_previous_) {
    const auto step = static_cast<std::uint16_t>(packet.sequence - previous_sequence_);
    const bool forward = step != 0 && step <= kMaxForwardSequenceStep;
    // A repeat of the last packet stays a duplicate even if it is a boot marker.
    if (step == 0 || (!forward && !boot)) {
      ++counters_.duplicates;
      if (report_all_) {
        packet.verdict = step == 0 ? PacketVerdict::duplicate : PacketVerdict::old;
        packet.device_time_us = previous_time_us_ + static_cast<std::int32_t>(time_raw_us - previous_time_raw_us_);
        packets_.push_back(std::move(packet));
      }
      return;
    }
    if (forward) {
      // A warm reset keeps the numbering (retained RAM): numbers skipped across it are still missing.
      packet.missing_before = step - 1u;
      counters_.sequence_gaps += step - 1u;
      // The signed 32-bit difference unwraps the device time, and allows the small backward steps
      // between a status packet ("now") and the next sample packet (time of its first, older scan).
      time_us = previous_time_us_ + static_cast<std::int32_t>(time_raw_us - previous_time_raw_us_);
    }
    // Not forward: a power-up restarted the numbering and the clock; the boot marker anchors both again.
    packet.verdict = boot ? PacketVerdict::reboot : step == 1 ? PacketVerdict::next : PacketVerdict::gap;
    if (boot) ++counters_.reboots;
  }
  if (boot || packet.type == RadioPacketType::status) {
    have_status_ = true;
    previous_resets_ = get_u16_le(packet.payload.data() + 32);
    previous_uptime_ms_ = get_u32_le(packet.payload.data() + 18);
  }
  have_previous_ = true;
  previous_sequence_ = packet.sequence;
  previous_time_raw_us_ = time_raw_us;
  previous_time_us_ = time_us;
  packet.device_time_us = time_us;
  packets_.push_back(std::move(packet));
  ++counters_.packets_ok;
}

std::optional<SamplePayload> parse_samples(const DecodedPacket& packet) {
  const auto& payload = packet.payload;
  if (packet.type != RadioPacketType::samples || payload.size() < 3 || payload.size() > 255) {
    return std::nullopt;
  }
  const std::uint8_t scan_count = payload[0];
  if (scan_count == 0 || kScanCountBySampleLength[payload.size()] != scan_count) {
    return std::nullopt;
  }
  // An odd last code's high nibble is padding and must be 0: otherwise the encoder is broken.
  if ((scan_count * kRadioChannels) % 2 == 1 && (payload.back() & 0xF0) != 0) return std::nullopt;
  SamplePayload samples;
  samples.scan_count = scan_count;
  samples.scan_period_us = get_u16_le(payload.data() + 1);
  samples.scans.resize(scan_count);
  const std::uint8_t* packed = payload.data() + 3;
  std::size_t code_index = 0;
  for (auto& scan : samples.scans) {
    for (auto& code : scan) {
      const std::uint8_t* pair = packed + 3 * (code_index / 2);
      code = (code_index % 2 == 0) ? static_cast<std::uint16_t>(pair[0] | ((pair[1] & 0x0F) << 8))
                                   : static_cast<std::uint16_t>((pair[1] >> 4) | (pair[2] << 4));
      ++code_index;
    }
  }
  return samples;
}

std::optional<StatusPayload> parse_status(const DecodedPacket& packet) {
  const auto& payload = packet.payload;
  if (packet.type != RadioPacketType::status || payload.size() != kRadioStatusPayloadBytes) {
    return std::nullopt;
  }
  const std::uint8_t* bytes = payload.data();
  StatusPayload status;
  status.packets_sent = get_u32_le(bytes + 0);
  status.tx_overflows = get_u32_le(bytes + 4);
  status.adc_overruns = get_u32_le(bytes + 8);
  status.fault_flags = get_u16_le(bytes + 12);
  status.last_temperature_code = get_u16_le(bytes + 14);
  status.firmware_version_major = bytes[16];
  status.firmware_version_minor = bytes[17];
  status.uptime_ms = get_u32_le(bytes + 18);
  status.battery_mv = get_u16_le(bytes + 22);
  status.commands_received = get_u32_le(bytes + 24);
  status.commands_rejected = get_u32_le(bytes + 28);
  status.resets = get_u16_le(bytes + 32);
  status.reset_cause = bytes[34];
  status.state = bytes[35];
  status.scan_period_us = get_u16_le(bytes + 36);
  for (std::size_t i = 0; i < 3; ++i) status.dac_codes[i] = bytes[38 + i];
  status.sample_packets = get_u16_le(bytes + 41);
  status.sample_crc32 = get_u32_le(bytes + 43);
  return status;
}

std::optional<AckPayload> parse_ack(const DecodedPacket& packet) {
  const auto& payload = packet.payload;
  const bool with_data = payload.size() >= kRadioAckBasePayloadBytes + 3 && payload.size() <= kRadioAckMaxPayloadBytes;
  if (packet.type != RadioPacketType::ack || (payload.size() != kRadioAckBasePayloadBytes && !with_data)) {
    return std::nullopt;
  }
  AckPayload ack;
  ack.command_sequence = get_u16_le(payload.data());
  ack.command_type = payload[2];
  ack.status = payload[3];
  if (with_data) {
    if (ack.status != 0) return std::nullopt;  // only a successful read carries data
    ack.nvm_offset = get_u16_le(payload.data() + 4);
    ack.data.assign(payload.begin() + 6, payload.end());
  }
  return ack;
}

std::vector<std::uint8_t> encode_command(std::uint8_t type, std::uint16_t sequence,
                                         std::span<const std::uint8_t> payload) {
  if (payload.size() > kCommandMaxPayloadBytes || type > 0x0F) {
    throw std::invalid_argument("encode_command: payload of " + std::to_string(payload.size()) +
                                " bytes (at most 66) or type above 15");
  }
  std::vector<std::uint8_t> packet = {kCommandSyncByte0, kCommandSyncByte1,
                                      static_cast<std::uint8_t>((kRadioFormatVersion << 4) | type),
                                      static_cast<std::uint8_t>(payload.size()),
                                      static_cast<std::uint8_t>(sequence & 0xFF), static_cast<std::uint8_t>(sequence >> 8)};
  packet.insert(packet.end(), payload.begin(), payload.end());
  const std::uint16_t crc = radio_crc16(std::span<const std::uint8_t>(packet).subspan(2));
  packet.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  packet.push_back(static_cast<std::uint8_t>(crc >> 8));
  return packet;
}

}  // namespace hil::harness
