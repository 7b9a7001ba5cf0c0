// The decoder against packets built by the firmware's own encoder (fw_core): the two sides share no
// code, so agreement here is agreement on docs/radio-protocol.md.
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "fw_commands.h"
#include "fw_crc16.h"
#include "fw_crc32.h"
#include "fw_packet.h"
#include "hil/radio/decoder.hpp"

namespace hil::harness {
namespace {

using Bytes = std::vector<std::uint8_t>;
using Scan = std::array<std::uint16_t, kRadioChannels>;

constexpr std::uint16_t kPeriodUs = 5000;

Scan scan_codes(std::uint32_t seed, std::uint32_t scan) {
  Scan codes{};
  for (std::size_t c = 0; c < codes.size(); ++c) {
    codes[c] = static_cast<std::uint16_t>((seed * 131u + scan * 97u + c * 613u + 0x321u) & 0x0FFFu);
  }
  return codes;
}

Bytes sample_packet(std::uint16_t sequence, std::uint64_t first_scan_time_us, std::size_t scan_count = 4,
                    std::uint32_t seed = 0) {
  std::vector<fw_scan_t> scans(scan_count);
  for (std::size_t s = 0; s < scan_count; ++s) {
    const Scan codes = scan_codes(seed, static_cast<std::uint32_t>(s));
    std::copy(codes.begin(), codes.end(), scans[s].codes);
    scans[s].t_ns = (first_scan_time_us + s * kPeriodUs) * 1000u + 321u;
  }
  Bytes packet(FW_PACKET_MAX_BYTES);
  const int length = fw_packet_build_samples(packet.data(), packet.size(), sequence, kPeriodUs, scans.data(),
                                             scans.size());
  EXPECT_GT(length, 0);
  packet.resize(static_cast<std::size_t>(length));
  return packet;
}

fw_status_report_t status_report(std::uint32_t seed) {
  return {.packets_sent = 1000 + seed,
          .tx_overflows = 3 + seed,
          .adc_overruns = 70000 + seed,
          .fault_flags = 0,
          .last_temperature_code = static_cast<std::uint16_t>(0x0BCD - seed),
          .version_major = 0,
          .version_minor = 1,
          .uptime_ms = 123456 + seed,
          .battery_mv = 3650,
          .commands_received = 9 + seed,
          .commands_rejected = 2,
          .resets = 3,
          .reset_cause = 1,
          .state = 1,
          .scan_period_us = 5000,
          .dac_codes = {120, 128, 140},
          .sample_packets = 50,
          .sample_crc32 = 0xCAFEF00Du + seed};
}

Bytes status_packet(std::uint16_t sequence, std::uint32_t time_us, std::uint32_t seed = 0) {
  const fw_status_report_t report = status_report(seed);
  Bytes packet(FW_PACKET_MAX_BYTES);
  const int length = fw_packet_build_status(packet.data(), packet.size(), sequence, time_us, &report);
  EXPECT_EQ(length, 59);
  packet.resize(static_cast<std::size_t>(length));
  return packet;
}

// A second of traffic as the firmware sends it: 50 sample packets, then a status packet.
std::vector<Bytes> one_second(std::uint16_t first_sequence = 0, std::uint64_t start_us = 1'000'000) {
  std::vector<Bytes> packets;
  for (std::uint16_t i = 0; i < 50; ++i) {
    packets.push_back(sample_packet(static_cast<std::uint16_t>(first_sequence + i), start_us + i * 20'000u, 4, i));
  }
  packets.push_back(status_packet(static_cast<std::uint16_t>(first_sequence + 50),
                                  static_cast<std::uint32_t>(start_us + 1'000'000u - 5'000u)));
  return packets;
}

Bytes concat(const std::vector<Bytes>& parts) {
  Bytes all;
  for (const Bytes& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

struct Decoded {
  std::vector<DecodedPacket> packets;
  RadioCounters counters;
};

Decoded decode_whole(const Bytes& stream) {
  RadioDecoder decoder;
  decoder.feed(stream);
  decoder.finish();
  return {decoder.take_packets(), decoder.counters()};
}

void expect_accounting_closes(const Decoded& d) {
  std::uint64_t packet_bytes = 0;
  for (const auto& packet : d.packets) packet_bytes += 12 + packet.payload.size();
  // Duplicates are whole packets too, but not delivered: they account for the rest.
  EXPECT_LE(packet_bytes + d.counters.bytes_skipped, d.counters.bytes_in);
  if (d.counters.duplicates == 0) {
    EXPECT_EQ(packet_bytes + d.counters.bytes_skipped, d.counters.bytes_in);
  }
}

TEST(RadioCrc, AgreesWithTheFirmwareAndTheCheckValue) {
  const Bytes check{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(radio_crc16(check), 0x29B1);
  std::mt19937 random(3);
  for (std::size_t length = 0; length < 300; length += 7) {
    Bytes data(length);
    for (auto& b : data) b = static_cast<std::uint8_t>(random());
    EXPECT_EQ(radio_crc16(data), fw_crc16(data.data(), data.size())) << length;
  }
}

TEST(RadioDecoder, FirmwarePacketsRoundTrip) {
  const std::vector<Bytes> packets = one_second(100, 2'000'000);
  const Decoded d = decode_whole(concat(packets));
  ASSERT_EQ(d.packets.size(), 51u);
  EXPECT_EQ(d.counters.packets_ok, 51u);
  EXPECT_EQ(d.counters.bytes_in, 50u * 57u + 59u);
  EXPECT_EQ(d.counters.bytes_skipped, 0u);
  EXPECT_EQ(d.counters.crc_rejected + d.counters.header_rejected + d.counters.sequence_gaps + d.counters.duplicates,
            0u);
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < 50; ++i) {
    const DecodedPacket& packet = d.packets[i];
    EXPECT_EQ(packet.type, RadioPacketType::samples);
    EXPECT_EQ(packet.sequence, 100 + i);
    EXPECT_EQ(packet.device_time_us, static_cast<std::int64_t>(2'000'000 + 20'000 * i));
    EXPECT_EQ(packet.stream_offset, offset);
    offset += packets[i].size();
    const auto samples = parse_samples(packet);
    ASSERT_TRUE(samples.has_value());
    EXPECT_EQ(samples->scan_count, 4);
    EXPECT_EQ(samples->scan_period_us, kPeriodUs);
    ASSERT_EQ(samples->scans.size(), 4u);
    for (std::uint32_t s = 0; s < 4; ++s) {
      EXPECT_EQ(samples->scans[s], scan_codes(static_cast<std::uint32_t>(i), s));
    }
    EXPECT_FALSE(parse_status(packet).has_value());
  }
  const DecodedPacket& status = d.packets[50];
  EXPECT_EQ(status.type, RadioPacketType::status);
  EXPECT_EQ(status.device_time_us, 2'995'000);
  const auto report = parse_status(status);
  ASSERT_TRUE(report.has_value());
  const fw_status_report_t sent = status_report(0);
  EXPECT_EQ(report->packets_sent, sent.packets_sent);
  EXPECT_EQ(report->tx_overflows, sent.tx_overflows);
  EXPECT_EQ(report->adc_overruns, sent.adc_overruns);
  EXPECT_EQ(report->fault_flags, sent.fault_flags);
  EXPECT_EQ(report->last_temperature_code, sent.last_temperature_code);
  EXPECT_EQ(report->firmware_version_major, 0);
  EXPECT_EQ(report->firmware_version_minor, 1);
  EXPECT_EQ(report->uptime_ms, sent.uptime_ms);
  EXPECT_EQ(report->battery_mv, sent.battery_mv);
  EXPECT_EQ(report->commands_received, sent.commands_received);
  EXPECT_EQ(report->commands_rejected, sent.commands_rejected);
  EXPECT_EQ(report->resets, sent.resets);
  EXPECT_EQ(report->reset_cause, sent.reset_cause);
  EXPECT_EQ(report->state, sent.state);
  EXPECT_EQ(report->scan_period_us, sent.scan_period_us);
  EXPECT_EQ(report->dac_codes, (std::array<std::uint8_t, 3>{120, 128, 140}));
  EXPECT_EQ(report->sample_packets, sent.sample_packets);
  EXPECT_EQ(report->sample_crc32, sent.sample_crc32);
  EXPECT_FALSE(parse_samples(status).has_value());
}

TEST(RadioDecoder, EveryScanCountRoundTrips) {
  std::vector<Bytes> packets;
  for (std::size_t k = 1; k <= kRadioMaxScansPerPacket; ++k) {
    packets.push_back(sample_packet(static_cast<std::uint16_t>(k), 1000 * k, k, static_cast<std::uint32_t>(k)));
  }
  const Decoded d = decode_whole(concat(packets));
  ASSERT_EQ(d.packets.size(), kRadioMaxScansPerPacket);
  for (std::size_t k = 1; k <= kRadioMaxScansPerPacket; ++k) {
    const auto samples = parse_samples(d.packets[k - 1]);
    ASSERT_TRUE(samples.has_value()) << k;
    ASSERT_EQ(samples->scans.size(), k);
    EXPECT_EQ(d.packets[k - 1].payload.size(), radio_sample_payload_bytes(k));
    EXPECT_EQ(samples->scans.back(), scan_codes(static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k - 1)));
  }
}

TEST(RadioDecoder, FlippedBitIsRejectedAndTheNextPacketDecodes) {
  std::vector<Bytes> packets{sample_packet(0, 0), sample_packet(1, 20'000), sample_packet(2, 40'000)};
  packets[1][30] ^= 0x08;  // a payload bit
  const Decoded d = decode_whole(concat(packets));
  ASSERT_EQ(d.packets.size(), 2u);
  EXPECT_EQ(d.packets[0].sequence, 0);
  EXPECT_EQ(d.packets[1].sequence, 2);
  EXPECT_EQ(d.packets[1].stream_offset, 2u * 57u);
  EXPECT_EQ(d.counters.crc_rejected, 1u);
  EXPECT_EQ(d.counters.sequence_gaps, 1u);
  EXPECT_EQ(d.counters.bytes_skipped, 57u);
  expect_accounting_closes(d);
}

TEST(RadioDecoder, AnySingleBitFlipLosesOnlyItsOwnPacket) {
  const std::vector<Bytes> clean{sample_packet(0, 0), sample_packet(1, 20'000), status_packet(2, 30'000),
                                 sample_packet(3, 40'000)};
  for (std::size_t victim : {std::size_t{1}, std::size_t{2}}) {
    for (std::size_t bit = 0; bit < clean[victim].size() * 8; ++bit) {
      std::vector<Bytes> packets = clean;
      packets[victim][bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      const Decoded d = decode_whole(concat(packets));
      ASSERT_EQ(d.packets.size(), 3u) << "victim " << victim << " bit " << bit;
      EXPECT_EQ(d.counters.sequence_gaps, 1u);
      EXPECT_EQ(d.counters.bytes_skipped, clean[victim].size());
      if (bit >= 16) {  // past the sync word, which is not CRC-covered: a flipped sync is just garbage
        EXPECT_GE(d.counters.crc_rejected + d.counters.header_rejected, 1u) << "bit " << bit;
      }
      expect_accounting_closes(d);
    }
  }
}

TEST(RadioDecoder, ResynchronisesAfterGarbageAndFalseSyncWords) {
  const Bytes leading{0x00, 0xFF, 0xEB, 0x12, 0x90, 0xEB};          // a lone 0xEB twice, no sync word
  const Bytes bad_header{0xEB, 0x90, 0x31, 0x2D, 0x55};              // sync, version 3: header reject
  const Bytes false_sync{0xEB, 0x90, 0x11, 0x2D, 0x01, 0x02, 0x03};  // plausible header claiming 57 bytes
  const std::vector<Bytes> packets = one_second();
  Bytes stream = leading;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    if (i == 10) stream.insert(stream.end(), bad_header.begin(), bad_header.end());
    // The false sync's claimed length spans the next real packet: the decoder must find that packet
    // by hunting again right after the rejected sync, not after the claimed length.
    if (i == 20) stream.insert(stream.end(), false_sync.begin(), false_sync.end());
    stream.insert(stream.end(), packets[i].begin(), packets[i].end());
  }
  const Decoded d = decode_whole(stream);
  ASSERT_EQ(d.packets.size(), packets.size());
  EXPECT_EQ(d.counters.bytes_skipped, leading.size() + bad_header.size() + false_sync.size());
  EXPECT_EQ(d.counters.header_rejected, 1u);
  EXPECT_EQ(d.counters.crc_rejected, 1u);
  EXPECT_EQ(d.counters.sequence_gaps, 0u);
  EXPECT_EQ(d.packets[0].stream_offset, leading.size());
  expect_accounting_closes(d);
}

TEST(RadioDecoder, RandomGarbageBetweenPacketsIsSkippedExactly) {
  std::mt19937 random(11);
  const std::vector<Bytes> packets = one_second();
  Bytes stream;
  std::size_t garbage_bytes = 0;
  for (const Bytes& packet : packets) {
    const std::size_t n = random() % 40;
    for (std::size_t i = 0; i < n; ++i) {
      // Biased towards sync bytes so that false starts actually occur.
      const std::uint32_t r = random() % 8;
      stream.push_back(r == 0 ? 0xEB : r == 1 ? 0x90 : static_cast<std::uint8_t>(random()));
    }
    garbage_bytes += n;
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  const Decoded d = decode_whole(stream);
  ASSERT_EQ(d.packets.size(), packets.size());
  EXPECT_EQ(d.counters.bytes_skipped, garbage_bytes);
  EXPECT_EQ(d.counters.sequence_gaps, 0u);
  expect_accounting_closes(d);
}

TEST(RadioDecoder, RemovedPacketIsOneSequenceGap) {
  std::vector<Bytes> packets = one_second();
  packets.erase(packets.begin() + 17);
  const Decoded d = decode_whole(concat(packets));
  EXPECT_EQ(d.packets.size(), 50u);
  EXPECT_EQ(d.counters.sequence_gaps, 1u);
  EXPECT_EQ(d.counters.duplicates, 0u);
}

TEST(RadioDecoder, RepeatedPacketIsADuplicateAndNotDeliveredTwice) {
  std::vector<Bytes> packets = one_second();
  packets.insert(packets.begin() + 18, packets[17]);
  const Decoded d = decode_whole(concat(packets));
  EXPECT_EQ(d.packets.size(), 51u);
  EXPECT_EQ(d.counters.packets_ok, 51u);
  EXPECT_EQ(d.counters.duplicates, 1u);
  EXPECT_EQ(d.counters.sequence_gaps, 0u);
  EXPECT_EQ(d.counters.bytes_skipped, 0u);
}

TEST(RadioDecoder, OldPacketCountsAsDuplicate) {
  const std::vector<Bytes> packets{sample_packet(1000, 0), sample_packet(1001, 20'000), sample_packet(990, 40'000),
                                   sample_packet(1002, 60'000)};
  const Decoded d = decode_whole(concat(packets));
  EXPECT_EQ(d.packets.size(), 3u);
  EXPECT_EQ(d.counters.duplicates, 1u);
  EXPECT_EQ(d.counters.sequence_gaps, 0u);
}

TEST(RadioDecoder, SequenceWrapIsNotAGap) {
  const std::vector<Bytes> packets{sample_packet(65534, 0), sample_packet(65535, 20'000), sample_packet(0, 40'000),
                                   status_packet(1, 45'000), sample_packet(2, 60'000)};
  const Decoded d = decode_whole(concat(packets));
  ASSERT_EQ(d.packets.size(), 5u);
  EXPECT_EQ(d.counters.sequence_gaps, 0u);
  EXPECT_EQ(d.counters.duplicates, 0u);
  EXPECT_EQ(d.packets[2].sequence, 0);
}

TEST(RadioDecoder, GapAcrossTheWrapCountsTheMissingNumbers) {
  const std::vector<Bytes> packets{sample_packet(65530, 0), sample_packet(3, 20'000)};
  const Decoded d = decode_whole(concat(packets));
  EXPECT_EQ(d.counters.sequence_gaps, 8u);  // 65531..65535, 0, 1, 2
}

TEST(RadioDecoder, DeviceTimeIsUnwrappedAcrossTwoToThe32Microseconds) {
  constexpr std::uint64_t kWrapUs = std::uint64_t{1} << 32;
  const std::uint64_t t0 = kWrapUs - 30'000;
  const std::vector<Bytes> packets{
      sample_packet(0, t0), sample_packet(1, t0 + 20'000),
      status_packet(2, static_cast<std::uint32_t>(t0 + 45'000)),  // after the wrap
      sample_packet(3, t0 + 40'000),                              // first scan older than the status
      sample_packet(4, t0 + 60'000), sample_packet(5, kWrapUs + kWrapUs + 1000)};
  const Decoded d = decode_whole(concat(packets));
  ASSERT_EQ(d.packets.size(), 6u);
  EXPECT_EQ(d.packets[0].device_time_us, static_cast<std::int64_t>(t0));
  EXPECT_EQ(d.packets[1].device_time_us, static_cast<std::int64_t>(t0 + 20'000));
  EXPECT_EQ(d.packets[2].device_time_us, static_cast<std::int64_t>(t0 + 45'000));
  EXPECT_EQ(d.packets[3].device_time_us, static_cast<std::int64_t>(t0 + 40'000));
  EXPECT_EQ(d.packets[4].device_time_us, static_cast<std::int64_t>(t0 + 60'000));
  // 2^32 us later: indistinguishable from 1000 us after the previous wrap; the doc says so.
  EXPECT_EQ(d.packets[5].device_time_us, static_cast<std::int64_t>(kWrapUs + 1000));
}

// Hours of stream: a packet every 1000 s (the unwrapping allows any step below 2^31 us) through two wraps
// of the 32-bit clock: every device time comes out as the 64-bit time the packet was made at.
TEST(RadioDecoder, DeviceTimeIsUnwrappedAcrossTwoWraps) {
  constexpr std::uint64_t kStepUs = 1'000'000'000;
  std::vector<Bytes> packets;
  for (std::uint16_t i = 0; i <= 9; ++i) packets.push_back(sample_packet(i, 5'000 + i * kStepUs));
  const Decoded d = decode_whole(concat(packets));
  ASSERT_EQ(d.packets.size(), 10u);
  for (std::size_t i = 0; i < d.packets.size(); ++i) {
    EXPECT_EQ(d.packets[i].device_time_us, static_cast<std::int64_t>(5'000 + i * kStepUs)) << "packet " << i;
  }
  EXPECT_GT(d.packets.back().device_time_us, static_cast<std::int64_t>(std::uint64_t{2} << 32));
}

// A stream with every kind of trouble, for the chunking tests.
Bytes troubled_stream() {
  std::vector<Bytes> packets = one_second(65500, (std::uint64_t{1} << 32) - 500'000);
  packets[5][20] ^= 0x01;                               // CRC reject
  packets[9][3] = 0xFE;                                 // header reject (no sample length of 254)
  packets.erase(packets.begin() + 12);                  // a gap
  packets.insert(packets.begin() + 20, packets[19]);    // a duplicate
  packets.insert(packets.begin() + 30, Bytes{0xEB, 0x90, 0x12, 0x2F, 0x00});  // false sync
  packets.push_back(Bytes(packets[0].begin(), packets[0].begin() + 30));        // truncated at the end
  return concat(packets);
}

TEST(RadioDecoder, OneByteAtATimeEqualsWhole) {
  const Bytes stream = troubled_stream();
  const Decoded whole = decode_whole(stream);
  RadioDecoder decoder;
  std::vector<DecodedPacket> packets;
  for (std::uint8_t byte : stream) {
    decoder.feed(std::span<const std::uint8_t>(&byte, 1));
    for (auto& p : decoder.take_packets()) packets.push_back(std::move(p));
  }
  decoder.finish();
  for (auto& p : decoder.take_packets()) packets.push_back(std::move(p));
  EXPECT_EQ(packets, whole.packets);
  EXPECT_EQ(decoder.counters(), whole.counters);
  EXPECT_EQ(whole.counters.crc_rejected, 2u) << "the flipped bit, and the false sync";
  EXPECT_EQ(whole.counters.header_rejected, 1u);
  EXPECT_EQ(whole.counters.sequence_gaps, 3u) << "rejected, header-rejected and removed packets";
  EXPECT_EQ(whole.counters.duplicates, 1u);
}

TEST(RadioDecoder, RandomChunksEqualWhole) {
  const Bytes stream = troubled_stream();
  const Decoded whole = decode_whole(stream);
  std::mt19937 random(5);
  for (int trial = 0; trial < 50; ++trial) {
    RadioDecoder decoder;
    std::size_t offset = 0;
    while (offset < stream.size()) {
      const std::size_t n = std::min<std::size_t>(stream.size() - offset, random() % 300);
      decoder.feed(std::span<const std::uint8_t>(stream).subspan(offset, n));
      offset += n;
    }
    decoder.finish();
    EXPECT_EQ(decoder.take_packets(), whole.packets) << "trial " << trial;
    EXPECT_EQ(decoder.counters(), whole.counters) << "trial " << trial;
  }
}

TEST(RadioDecoder, TruncatedFinalPacketIsCountedAtFinish) {
  std::vector<Bytes> packets = one_second();
  const Bytes tail(packets[3].begin(), packets[3].begin() + 30);
  packets.resize(3);
  Bytes stream = concat(packets);
  stream.insert(stream.end(), tail.begin(), tail.end());

  RadioDecoder decoder;
  decoder.feed(stream);
  EXPECT_EQ(decoder.take_packets().size(), 3u);
  EXPECT_EQ(decoder.counters().bytes_skipped, 0u) << "still waiting for the rest of packet 3";
  decoder.finish();
  EXPECT_TRUE(decoder.take_packets().empty());
  EXPECT_EQ(decoder.counters().bytes_skipped, tail.size());
  EXPECT_EQ(decoder.counters().bytes_in, stream.size());
}

TEST(RadioDecoder, FinishFindsPacketsBehindAnUnfinishedFalseSync) {
  // A false sync claims 267 bytes; only a status packet (59 bytes) follows before the stream ends.
  Bytes stream{0xEB, 0x90, 0x11, 0xFF};
  const Bytes status = status_packet(7, 1234);
  stream.insert(stream.end(), status.begin(), status.end());
  RadioDecoder decoder;
  decoder.feed(stream);
  EXPECT_TRUE(decoder.take_packets().empty());
  decoder.finish();
  const auto packets = decoder.take_packets();
  ASSERT_EQ(packets.size(), 1u);
  EXPECT_EQ(packets[0].sequence, 7);
  EXPECT_EQ(packets[0].stream_offset, 4u);
  EXPECT_EQ(decoder.counters().bytes_skipped, 4u);
}

TEST(RadioParse, RejectsPayloadsThatDisagreeWithThemselves) {
  DecodedPacket packet;
  packet.type = RadioPacketType::samples;
  packet.payload.assign(radio_sample_payload_bytes(4), 0);
  packet.payload[0] = 3;  // the length says 4 scans
  EXPECT_FALSE(parse_samples(packet).has_value());
  packet.payload[0] = 0;
  EXPECT_FALSE(parse_samples(packet).has_value());
  packet.payload[0] = 4;
  EXPECT_TRUE(parse_samples(packet).has_value());
  packet.payload.resize(2);
  EXPECT_FALSE(parse_samples(packet).has_value());
  packet.type = RadioPacketType::status;
  packet.payload.assign(17, 0);
  EXPECT_FALSE(parse_status(packet).has_value());
}

}  // namespace
}  // namespace hil::harness

// ---- Acknowledgements, commands and the end-to-end CRC: the harness's side against the firmware's. ----
namespace hil::harness {
namespace {

TEST(RadioAck, FirmwareAcknowledgementsDecode) {
  const std::uint8_t data[5] = {1, 2, 3, 4, 5};
  const fw_ack_t acks[] = {{0x1234, FW_CMD_SET_SCAN_PERIOD, FW_ACK_OK, 0, 0, nullptr},
                           {0xFFFF, 0x7, FW_ACK_UNKNOWN_COMMAND, 0, 0, nullptr},
                           {7, FW_CMD_READ_NVM, FW_ACK_OK, 300, 5, data}};
  Bytes stream;
  for (std::size_t i = 0; i < 3; ++i) {
    Bytes packet(FW_PACKET_MAX_BYTES);
    const int n = fw_ack_build(packet.data(), packet.size(), static_cast<std::uint16_t>(10 + i), 1000, &acks[i]);
    ASSERT_GT(n, 0);
    stream.insert(stream.end(), packet.begin(), packet.begin() + n);
  }
  RadioDecoder decoder;
  decoder.feed(stream);
  const auto packets = decoder.take_packets();
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(decoder.counters().header_rejected, 0u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(packets[i].type, RadioPacketType::ack);
    const auto ack = parse_ack(packets[i]);
    ASSERT_TRUE(ack.has_value()) << i;
    EXPECT_EQ(ack->command_sequence, acks[i].command_sequence);
    EXPECT_EQ(ack->command_type, acks[i].command_type);
    EXPECT_EQ(ack->status, acks[i].status);
  }
  const auto read = parse_ack(packets[2]);
  EXPECT_EQ(read->nvm_offset, 300);
  EXPECT_EQ(read->data, (std::vector<std::uint8_t>{1, 2, 3, 4, 5}));
  EXPECT_FALSE(parse_status(packets[0]).has_value());
}

TEST(RadioAck, HeaderCheckAcceptsOnlyTheAckLengths) {
  // N = 5 and 6 are not acknowledgement lengths (4, or 6 + 1..64 data bytes): header rejects.
  for (std::uint8_t n : {0, 3, 5, 6, 71, 255}) {
    Bytes packet{0xEB, 0x90, 0x13, n, 0, 0, 0, 0, 0, 0};
    packet.resize(12u + n, 0);
    RadioDecoder decoder;
    decoder.feed(packet);
    decoder.finish();
    EXPECT_GE(decoder.counters().header_rejected, 1u) << int(n);
    EXPECT_TRUE(decoder.take_packets().empty());
  }
}

TEST(RadioCommand, EncoderMatchesTheDocumentAndTheFirmwareParser) {
  // The worked examples of docs/radio-protocol.md.
  const std::uint8_t period[2] = {0x88, 0x13};
  EXPECT_EQ(encode_command(0xA, 0x1234, period), (Bytes{0x14, 0x6F, 0x1A, 0x02, 0x34, 0x12, 0x88, 0x13, 0x6D, 0xAD}));
  EXPECT_EQ(encode_command(0x8, 0x0001, {}), (Bytes{0x14, 0x6F, 0x18, 0x00, 0x01, 0x00, 0x95, 0x29}));
  // Every command type the harness sends is parsed by the firmware as sent.
  fw_cmd_parser_t parser;
  fw_cmd_parser_reset(&parser);
  const std::uint8_t key_reset[1] = {0xA5}, key_watchdog[1] = {0x5A}, read[3] = {0x10, 0x00, 8};
  const std::uint8_t write[4] = {0x20, 0x00, 0xAB, 0xCD};
  const std::vector<std::pair<std::uint8_t, std::span<const std::uint8_t>>> commands = {
      {0x8, {}}, {0x9, {}}, {0xA, period}, {0xB, read}, {0xC, write}, {0xD, key_reset}, {0xE, key_watchdog}};
  std::uint16_t sequence = 100;
  for (const auto& [type, payload] : commands) {
    for (std::uint8_t byte : encode_command(type, sequence, payload)) {
      ASSERT_TRUE(fw_cmd_parser_push(&parser, byte));
    }
    fw_command_t command{};
    ASSERT_TRUE(fw_cmd_parser_poll(&parser, &command)) << int(type);
    EXPECT_EQ(command.type, type);
    EXPECT_EQ(command.sequence, sequence);
    EXPECT_EQ(command.status, FW_ACK_OK) << int(type);
    ++sequence;
  }
  EXPECT_THROW(encode_command(0xC, 0, Bytes(67, 0)), std::invalid_argument);
}

TEST(RadioCrc32, MatchesTheFirmwares) {
  const Bytes check{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(~radio_crc32_update(kRadioCrc32Init, check), 0xCBF43926u);
  Bytes data(1000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 37 + 11);
  EXPECT_EQ(~radio_crc32_update(kRadioCrc32Init, data), fw_crc32(data.data(), data.size()));
}

// ---- Per-packet verdicts, reboots and the packets lost at the end (docs/radio-protocol.md). ----

Bytes boot_marker(std::uint16_t sequence, std::uint32_t time_us, std::uint16_t resets) {
  fw_status_report_t report = status_report(0);
  report.state = FW_STATUS_STATE_TRANSMITTING | FW_STATUS_STATE_BOOT;
  report.uptime_ms = 0;
  report.resets = resets;
  report.sample_packets = 0;
  Bytes packet(FW_PACKET_MAX_BYTES);
  packet.resize(static_cast<std::size_t>(fw_packet_build_status(packet.data(), packet.size(), sequence, time_us, &report)));
  return packet;
}

Decoded decode_reporting_all(const Bytes& stream) {
  RadioDecoder decoder(/*report_all=*/true);
  decoder.feed(stream);
  decoder.finish();
  return {decoder.take_packets(), decoder.counters()};
}

TEST(RadioVerdicts, EachPacketSaysWhatItsSequenceNumberMeant) {
  Bytes corrupt = sample_packet(13, 80'000);
  corrupt[20] ^= 0x04;
  const Bytes garbage{0x00, 0xEB, 0x11, 0x22, 0x33};
  const Decoded d = decode_reporting_all(concat({sample_packet(10, 0), sample_packet(11, 20'000), sample_packet(11, 20'000),
                                                 sample_packet(5, 30'000), sample_packet(14, 60'000), garbage, corrupt,
                                                 sample_packet(15, 100'000)}));
  ASSERT_EQ(d.packets.size(), 7u);
  const std::vector<PacketVerdict> expected = {PacketVerdict::first, PacketVerdict::next, PacketVerdict::duplicate,
                                               PacketVerdict::old, PacketVerdict::gap, PacketVerdict::crc_rejected,
                                               PacketVerdict::next};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(packet_verdict_name(d.packets[i].verdict), std::string(packet_verdict_name(expected[i]))) << i;
  }
  EXPECT_EQ(d.packets[4].missing_before, 2u) << "12 and 13 are missing";
  EXPECT_EQ(d.packets[5].sequence, 13);
  EXPECT_NE(d.packets[5].crc_received, d.packets[5].crc_computed);
  EXPECT_EQ(d.packets[5].skipped_before, garbage.size());
  EXPECT_EQ(d.packets[6].skipped_before, garbage.size() + corrupt.size()) << "resync after the garbage and the reject";
  // The counters are a plain decoder's.
  RadioDecoder plain;
  plain.feed(concat({sample_packet(10, 0), sample_packet(11, 20'000), sample_packet(11, 20'000), sample_packet(5, 30'000),
                     sample_packet(14, 60'000), garbage, corrupt, sample_packet(15, 100'000)}));
  plain.finish();
  EXPECT_EQ(plain.counters(), d.counters);
  EXPECT_EQ(plain.take_packets().size(), 4u);
  EXPECT_EQ(d.counters.sequence_gaps, 2u) << "12 and 13 before 14; the rejected 13 after it changes nothing";
}

TEST(RadioVerdicts, APowerUpRestartIsRecognisedByItsBootMarkerAndCountsGoOn) {
  // 200 packets, then the device powers up again: numbering and clock restart.
  std::vector<Bytes> stream = {boot_marker(0, 1000, 0)};
  for (std::uint16_t i = 1; i < 200; ++i) stream.push_back(sample_packet(i, 5000u + i * 20'000u));
  stream.push_back(boot_marker(0, 900, 0));
  for (std::uint16_t i = 1; i < 20; ++i) stream.push_back(sample_packet(i, 5000u + i * 20'000u));
  const Decoded d = decode_whole(concat(stream));
  EXPECT_EQ(d.counters.packets_ok, 220u) << "nothing after the restart is old";
  EXPECT_EQ(d.counters.duplicates, 0u);
  EXPECT_EQ(d.counters.sequence_gaps, 0u);
  EXPECT_EQ(d.counters.reboots, 1u);
  ASSERT_EQ(d.packets.size(), 220u);
  EXPECT_EQ(d.packets[0].verdict, PacketVerdict::first);
  EXPECT_EQ(d.packets[200].verdict, PacketVerdict::reboot);
  EXPECT_EQ(d.packets[200].device_time_us, 900) << "the clock restarted: re-anchored, not unwrapped";
  EXPECT_EQ(d.packets[201].verdict, PacketVerdict::next);
}

TEST(RadioVerdicts, AWarmResetKeepsTheNumberingAndItsLostPacketsAreAGap) {
  std::vector<Bytes> stream;
  for (std::uint16_t i = 0; i < 10; ++i) stream.push_back(sample_packet(i, i * 20'000u));
  stream.push_back(boot_marker(13, 400'000, 1));  // 10, 11, 12 died in the transmit queue at the reset
  stream.push_back(sample_packet(14, 405'000));
  const Decoded d = decode_whole(concat(stream));
  EXPECT_EQ(d.counters.reboots, 1u);
  EXPECT_EQ(d.counters.sequence_gaps, 3u);
  ASSERT_EQ(d.packets.size(), 12u);
  EXPECT_EQ(d.packets[10].verdict, PacketVerdict::reboot);
  EXPECT_EQ(d.packets[10].missing_before, 3u);
}

TEST(RadioVerdicts, ALostBootMarkerIsMadeUpForByTheNextStatusPacketsResetCount) {
  const Decoded d = decode_whole(concat({status_packet(0, 1000, 0), sample_packet(1, 20'000),
                                         [] {
                                           fw_status_report_t r = status_report(0);
                                           r.resets = 4;  // the previous one said 3
                                           Bytes p(FW_PACKET_MAX_BYTES);
                                           p.resize(static_cast<std::size_t>(fw_packet_build_status(p.data(), p.size(), 7, 900'000, &r)));
                                           return p;
                                         }()}));
  EXPECT_EQ(d.counters.reboots, 1u);
  ASSERT_EQ(d.packets.size(), 3u);
  EXPECT_EQ(d.packets[2].verdict, PacketVerdict::reboot);
  EXPECT_EQ(d.packets[2].missing_before, 5u);
}

TEST(RadioVerdicts, ARepeatedBootMarkerIsADuplicateNotASecondBoot) {
  const Bytes marker = boot_marker(40, 1000, 2);
  const Decoded d = decode_whole(concat({sample_packet(39, 0), marker, marker}));
  EXPECT_EQ(d.counters.reboots, 1u);
  EXPECT_EQ(d.counters.duplicates, 1u);
}

TEST(RadioDecoder, PacketsSentAfterTheLastOneReceivedAreCountedWhenTheSenderSaysHowMany) {
  std::vector<Bytes> packets = one_second();
  packets.resize(21);  // the rest of the second never arrived
  RadioDecoder decoder;
  decoder.feed(concat(packets));
  decoder.finish();
  EXPECT_EQ(decoder.counters().sequence_gaps, 0u);
  EXPECT_EQ(decoder.last_sequence(), std::optional<std::uint16_t>(20));
  decoder.count_missing_at_end(50);
  EXPECT_EQ(decoder.counters().missing_at_end, 30u);
  decoder.count_missing_at_end(20);
  EXPECT_EQ(decoder.counters().missing_at_end, 0u) << "a later call replaces the count";
  RadioDecoder empty;
  empty.count_missing_at_end(7);
  EXPECT_EQ(empty.counters().missing_at_end, 0u) << "nothing accepted: the caller knows better";
}

TEST(RadioParse, ANonZeroPaddingNibbleIsAMalformedPayload) {
  Bytes packet = sample_packet(1, 0, 1);  // 7 codes: the last byte is the odd code's high nibble + padding
  DecodedPacket decoded = decode_whole(packet).packets.at(0);
  ASSERT_TRUE(parse_samples(decoded));
  decoded.payload.back() |= 0x10;
  EXPECT_FALSE(parse_samples(decoded));
}

}  // namespace
}  // namespace hil::harness
