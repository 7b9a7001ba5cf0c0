// Pure functions of the firmware core: CRC-16, 12-bit packing, packet layout, transmit queue.
#include <array>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fw_byte_queue.h"
#include "fw_crc16.h"
#include "fw_error.h"
#include "fw_pack12.h"
#include "fw_packet.h"

namespace {

using ::testing::ElementsAreArray;

std::vector<std::uint8_t> bytes_of(const char* text) {
  return std::vector<std::uint8_t>(text, text + std::strlen(text));
}

TEST(FwCrc16, CheckValueOfCcittFalse) {
  const auto data = bytes_of("123456789");
  EXPECT_EQ(fw_crc16(data.data(), data.size()), 0x29B1);
}

TEST(FwCrc16, EmptyInputIsTheInitialValue) {
  EXPECT_EQ(fw_crc16(nullptr, 0), 0xFFFF);
}

TEST(FwCrc16, UpdateInPiecesEqualsOneCall) {
  const auto data = bytes_of("the quick brown fox jumps over the lazy dog");
  std::uint16_t crc = FW_CRC16_INIT;
  crc = fw_crc16_update(crc, data.data(), 10);
  crc = fw_crc16_update(crc, data.data() + 10, data.size() - 10);
  EXPECT_EQ(crc, fw_crc16(data.data(), data.size()));
}

TEST(FwPack12, PacksAPairIntoThreeBytes) {
  const std::array<std::uint16_t, 2> codes{0xABC, 0x123};
  std::array<std::uint8_t, 3> packed{};
  EXPECT_EQ(fw_pack12(codes.data(), codes.size(), packed.data()), 3u);
  EXPECT_THAT(packed, ElementsAreArray({0xBC, 0x3A, 0x12}));
}

TEST(FwPack12, OddLastCodeTakesTwoBytesWithHighNibbleClear) {
  const std::array<std::uint16_t, 3> codes{0x001, 0x002, 0xFFF};
  std::array<std::uint8_t, 5> packed;
  packed.fill(0xEE);  // stale bytes must not leak into the packed output
  EXPECT_EQ(fw_pack12(codes.data(), codes.size(), packed.data()), 5u);
  EXPECT_THAT(packed, ElementsAreArray({0x01, 0x20, 0x00, 0xFF, 0x0F}));
}

TEST(FwPack12, ByteCountIsCeilingOfTwelveBitsPerCode) {
  for (unsigned n = 0; n <= 200; ++n) {
    EXPECT_EQ(FW_PACK12_BYTES(n), (12u * n + 7u) / 8u) << n;
  }
  EXPECT_EQ(FW_PACK12_BYTES(28u), 42u);
}

TEST(FwPack12, RoundTripsRandomCodesAndKeepsOnlyTwelveBits) {
  std::mt19937 random(7);
  for (std::size_t count = 1; count <= 61; ++count) {
    std::vector<std::uint16_t> codes(count);
    for (auto& code : codes) {
      code = static_cast<std::uint16_t>(random());  // upper nibble set half the time
    }
    std::vector<std::uint8_t> packed(FW_PACK12_BYTES(count) + 4, 0xA5);
    ASSERT_EQ(fw_pack12(codes.data(), count, packed.data()), FW_PACK12_BYTES(count));
    EXPECT_EQ(packed[FW_PACK12_BYTES(count)], 0xA5) << "wrote past the packed size";
    std::vector<std::uint16_t> unpacked(count);
    ASSERT_EQ(fw_unpack12(packed.data(), count, unpacked.data()), FW_PACK12_BYTES(count));
    for (std::size_t i = 0; i < count; ++i) {
      EXPECT_EQ(unpacked[i], codes[i] & 0x0FFF) << "count " << count << " index " << i;
    }
  }
}

fw_scan_t scan_of(std::array<std::uint16_t, 7> codes, std::uint64_t t_ns) {
  fw_scan_t scan{};
  std::copy(codes.begin(), codes.end(), scan.codes);
  scan.t_ns = t_ns;
  return scan;
}

// Expected bytes computed independently of this code base from docs/radio-protocol.md.
TEST(FwPacket, OneScanSamplePacketByteByByte) {
  const fw_scan_t scan =
      scan_of({0x123, 0x456, 0x789, 0xABC, 0xDEF, 0x0F0, 0xFFF}, 0x89ABCDEFull * 1000u + 999u);
  std::array<std::uint8_t, FW_PACKET_MAX_BYTES> packet{};
  ASSERT_EQ(fw_packet_build_samples(packet.data(), packet.size(), 0x1234, 5000, &scan, 1), 26);
  const std::vector<std::uint8_t> expected{
      0xEB, 0x90,              // sync
      0x11,                    // version 1, type 1 (samples)
      0x0E,                    // N = 3 + ceil(7 * 12 / 8) = 14
      0x34, 0x12,              // sequence 0x1234
      0xEF, 0xCD, 0xAB, 0x89,  // device time 0x89ABCDEF us (the ns remainder is truncated)
      0x01,                    // scan count
      0x88, 0x13,              // scan period 5000 us
      0x23, 0x61, 0x45, 0x89, 0xC7, 0xAB, 0xEF, 0x0D, 0x0F, 0xFF, 0x0F,  // 7 codes, 12 bits each
      0x56, 0x0C};             // CRC-16/CCITT-FALSE over bytes 2..23
  EXPECT_THAT(std::vector<std::uint8_t>(packet.begin(), packet.begin() + 26), ElementsAreArray(expected));
}

TEST(FwPacket, FourScanSamplePacketLayout) {
  std::array<fw_scan_t, 4> scans{};
  for (unsigned s = 0; s < 4; ++s) {
    for (unsigned c = 0; c < 7; ++c) {
      scans[s].codes[c] = static_cast<std::uint16_t>(0x100 * s + 0x10 * c + 1);
    }
    scans[s].t_ns = 5'000'000ull * s + 123'456'789ull;
  }
  std::array<std::uint8_t, FW_PACKET_MAX_BYTES> packet{};
  const int length = fw_packet_build_samples(packet.data(), packet.size(), 7, 5000, scans.data(), 4);
  ASSERT_EQ(length, 57);
  EXPECT_EQ(FW_SAMPLE_PAYLOAD_BYTES(4u), 45u);
  EXPECT_EQ(packet[0], 0xEB);
  EXPECT_EQ(packet[1], 0x90);
  EXPECT_EQ(packet[2], 0x11);
  EXPECT_EQ(packet[3], 45);
  EXPECT_EQ(packet[4] | (packet[5] << 8), 7);
  const std::uint32_t time_us = packet[6] | (packet[7] << 8) | (packet[8] << 16) |
                                (static_cast<std::uint32_t>(packet[9]) << 24);
  EXPECT_EQ(time_us, 123'456u) << "time of the first scan";
  EXPECT_EQ(packet[10], 4);
  EXPECT_EQ(packet[11] | (packet[12] << 8), 5000);
  for (unsigned s = 0; s < 4; ++s) {  // scan-major, mux order
    for (unsigned c = 0; c < 7; ++c) {
      EXPECT_EQ(fw_pack12_get(&packet[13], s * 7 + c), scans[s].codes[c]) << s << "," << c;
    }
  }
  const std::uint16_t crc = fw_crc16(&packet[2], 53);
  EXPECT_EQ(packet[55], crc & 0xFF);
  EXPECT_EQ(packet[56], crc >> 8);
}

TEST(FwPacket, StatusPacketByteByByte) {
  const fw_status_report_t status{.packets_sent = 0x11223344,
                                  .tx_overflows = 5,
                                  .adc_overruns = 0x00010002,
                                  .fault_flags = 0x8003,
                                  .last_temperature_code = 0x0ABC,
                                  .version_major = 0,
                                  .version_minor = 2,
                                  .uptime_ms = 0x00ABCDEF,
                                  .battery_mv = 3700,
                                  .commands_received = 7,
                                  .commands_rejected = 2,
                                  .resets = 1,
                                  .reset_cause = 1,
                                  .state = FW_STATUS_STATE_TRANSMITTING,
                                  .scan_period_us = 5000,
                                  .dac_codes = {0x80, 0x7E, 0x83},
                                  .sample_packets = 50,
                                  .sample_crc32 = 0xDEADBEEF};
  std::array<std::uint8_t, FW_PACKET_MAX_BYTES> packet{};
  ASSERT_EQ(fw_packet_build_status(packet.data(), packet.size(), 0xBEEF, 0x01020304, &status), 59);
  const std::vector<std::uint8_t> expected{
      0xEB, 0x90, 0x12, 0x2F,  // sync, version 1 type 2 (status), N = 47
      0xEF, 0xBE,              // sequence
      0x04, 0x03, 0x02, 0x01,  // device time us
      0x44, 0x33, 0x22, 0x11,  // packets_sent
      0x05, 0x00, 0x00, 0x00,  // tx_overflows
      0x02, 0x00, 0x01, 0x00,  // adc_overruns
      0x03, 0x80,              // fault_flags
      0xBC, 0x0A,              // last temperature code
      0x00, 0x02,              // firmware version 0.2
      0xEF, 0xCD, 0xAB, 0x00,  // uptime ms
      0x74, 0x0E,              // battery 3700 mV
      0x07, 0x00, 0x00, 0x00,  // commands received
      0x02, 0x00, 0x00, 0x00,  // commands rejected
      0x01, 0x00,              // resets
      0x01,                    // reset cause: watchdog
      0x01,                    // state: transmitting
      0x88, 0x13,              // scan period 5000 us
      0x80, 0x7E, 0x83,        // DAC trims x, y, z
      0x32, 0x00,              // sample packets since the previous status
      0xEF, 0xBE, 0xAD, 0xDE,  // their payloads' CRC-32
      0xE4, 0xF8};             // CRC
  EXPECT_THAT(std::vector<std::uint8_t>(packet.begin(), packet.begin() + 59), ElementsAreArray(expected));
}

TEST(FwPacket, LargestSamplePacketFillsThePayloadLengthByte) {
  std::array<fw_scan_t, FW_SAMPLE_MAX_SCANS> scans{};
  std::array<std::uint8_t, FW_PACKET_MAX_BYTES> packet{};
  EXPECT_EQ(fw_packet_build_samples(packet.data(), packet.size(), 0, 5000, scans.data(), FW_SAMPLE_MAX_SCANS),
            static_cast<int>(FW_PACKET_MAX_BYTES));
  EXPECT_EQ(packet[3], 255);
}

TEST(FwPacket, RejectsBadArgumentsAndSmallBuffers) {
  std::array<fw_scan_t, FW_SAMPLE_MAX_SCANS + 1> scans{};
  std::array<std::uint8_t, FW_PACKET_MAX_BYTES> packet{};
  EXPECT_EQ(fw_packet_build_samples(packet.data(), packet.size(), 0, 5000, scans.data(), 0), FW_ERR_ARG);
  EXPECT_EQ(fw_packet_build_samples(packet.data(), packet.size(), 0, 5000, scans.data(), FW_SAMPLE_MAX_SCANS + 1),
            FW_ERR_ARG);
  EXPECT_EQ(fw_packet_build_samples(nullptr, packet.size(), 0, 5000, scans.data(), 1), FW_ERR_ARG);
  EXPECT_EQ(fw_packet_build_samples(packet.data(), 56, 0, 5000, scans.data(), 4), FW_ERR_BUFFER_TOO_SMALL);
  const fw_status_report_t status{};
  EXPECT_EQ(fw_packet_build_status(packet.data(), 29, 0, 0, &status), FW_ERR_BUFFER_TOO_SMALL);
  EXPECT_EQ(fw_packet_build_status(packet.data(), packet.size(), 0, 0, nullptr), FW_ERR_ARG);
}

TEST(FwByteQueue, TakesWholeOrNothingAndWrapsInOrder) {
  fw_byte_queue_t queue;
  fw_byte_queue_reset(&queue);
  std::vector<std::uint8_t> chunk(300);
  std::vector<std::uint8_t> pushed;
  std::vector<std::uint8_t> popped;
  std::uint8_t next = 0;
  for (int round = 0; round < 20; ++round) {
    for (auto& b : chunk) b = next++;
    const std::size_t free_before = fw_byte_queue_free(&queue);
    const bool taken = fw_byte_queue_push_all(&queue, chunk.data(), chunk.size());
    EXPECT_EQ(taken, free_before >= chunk.size());
    if (taken) {
      pushed.insert(pushed.end(), chunk.begin(), chunk.end());
    } else {
      EXPECT_EQ(fw_byte_queue_free(&queue), free_before) << "a refused push must change nothing";
      next = static_cast<std::uint8_t>(next - chunk.size());
    }
    // Drain a part, contiguous span by span, as the UART pump does.
    std::size_t to_drain = 250;
    while (to_drain > 0 && fw_byte_queue_count(&queue) > 0) {
      std::size_t contiguous = 0;
      const std::uint8_t* bytes = fw_byte_queue_peek(&queue, &contiguous);
      const std::size_t n = std::min(contiguous, to_drain);
      popped.insert(popped.end(), bytes, bytes + n);
      fw_byte_queue_drop(&queue, n);
      to_drain -= n;
    }
    EXPECT_EQ(fw_byte_queue_count(&queue) + fw_byte_queue_free(&queue), static_cast<std::size_t>(FW_TX_QUEUE_BYTES));
  }
  ASSERT_LE(popped.size(), pushed.size());
  EXPECT_TRUE(std::equal(popped.begin(), popped.end(), pushed.begin()));
}

}  // namespace
