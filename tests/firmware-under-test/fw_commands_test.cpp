// Downlink commands: the streaming parser (every command type, resync after garbage, a command inside a
// false candidate, malformed and unknown commands rejected and counted) and the acknowledgement packet.
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fake_hal.hpp"
#include "fw_commands.h"
#include "fw_crc16.h"
#include "fw_error.h"
#include "fw_packet.h"

namespace {

using Bytes = std::vector<std::uint8_t>;
using ::testing::ElementsAreArray;

fw_command_t command(std::uint8_t type, std::uint16_t sequence) {
  fw_command_t c{};
  c.type = type;
  c.sequence = sequence;
  return c;
}

Bytes build(const fw_command_t& c, int override_length = -1) {
  Bytes packet(FW_CMD_MAX_BYTES);
  const int n = fw_cmd_build(packet.data(), packet.size(), &c, override_length);
  EXPECT_GT(n, 0);
  packet.resize(n > 0 ? static_cast<std::size_t>(n) : 0u);
  return packet;
}

class FwCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_hal::reset();
    fw_cmd_parser_reset(&parser);
  }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }

  // Feeds bytes one at a time, as the UART receive path would, and collects every decoded command.
  std::vector<fw_command_t> feed(const Bytes& bytes) {
    std::vector<fw_command_t> out;
    for (std::uint8_t b : bytes) {
      EXPECT_TRUE(fw_cmd_parser_push(&parser, b)) << "push after a drained poll must succeed";
      fw_command_t c;
      while (fw_cmd_parser_poll(&parser, &c)) {
        out.push_back(c);
      }
    }
    return out;
  }
  const fw_cmd_counters_t& counters() const { return *fw_cmd_parser_counters(&parser); }

  fw_cmd_parser_t parser;
};

TEST_F(FwCommands, EveryCommandRoundTrips) {
  std::vector<fw_command_t> sent;
  sent.push_back(command(FW_CMD_START, 1));
  sent.push_back(command(FW_CMD_STOP, 2));
  auto rate = command(FW_CMD_SET_SCAN_PERIOD, 3);
  rate.scan_period_us = 2500;
  sent.push_back(rate);
  auto read = command(FW_CMD_READ_NVM, 4);
  read.nvm_offset = 300;
  read.nvm_length = 64;
  sent.push_back(read);
  auto write = command(FW_CMD_WRITE_NVM, 5);
  write.nvm_offset = 360;
  write.nvm_length = 8;
  for (int i = 0; i < 8; ++i) write.nvm_data[i] = static_cast<std::uint8_t>(0xA0 + i);
  sent.push_back(write);
  auto reset = command(FW_CMD_RESET, 0xFFFF);
  reset.reset_key = FW_CMD_RESET_KEY;
  sent.push_back(reset);

  Bytes stream;
  for (const auto& c : sent) {
    const auto p = build(c);
    stream.insert(stream.end(), p.begin(), p.end());
  }
  const auto got = feed(stream);
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].status, FW_ACK_OK) << i;
    EXPECT_EQ(got[i].type, sent[i].type) << i;
    EXPECT_EQ(got[i].sequence, sent[i].sequence) << i;
  }
  EXPECT_EQ(got[2].scan_period_us, 2500);
  EXPECT_EQ(got[3].nvm_offset, 300);
  EXPECT_EQ(got[3].nvm_length, 64);
  EXPECT_EQ(got[4].nvm_offset, 360);
  ASSERT_EQ(got[4].nvm_length, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(got[4].nvm_data[i], 0xA0 + i);
  EXPECT_EQ(counters().accepted, 6u);
  EXPECT_EQ(fw_cmd_commands_received(&counters()), 6u);
  EXPECT_EQ(fw_cmd_commands_rejected(&counters()), 0u);
  EXPECT_EQ(counters().bytes_skipped, 0u);
  EXPECT_EQ(counters().bytes_in, stream.size());
}

TEST_F(FwCommands, PacketLayoutIsTheDocumentedOne) {
  auto c = command(FW_CMD_SET_SCAN_PERIOD, 0x1234);
  c.scan_period_us = 5000;  // 0x1388
  const auto p = build(c);
  ASSERT_EQ(p.size(), 10u);
  EXPECT_THAT(Bytes(p.begin(), p.begin() + 8), ElementsAreArray({0x14, 0x6F, 0x1A, 0x02, 0x34, 0x12, 0x88, 0x13}));
  const std::uint16_t crc = fw_crc16(&p[2], 6);
  EXPECT_EQ(p[8], crc & 0xFF);
  EXPECT_EQ(p[9], crc >> 8);
  // The pinned bytes of docs/radio-protocol.md, "Downlink".
  EXPECT_THAT(p, ElementsAreArray({0x14, 0x6F, 0x1A, 0x02, 0x34, 0x12, 0x88, 0x13, 0x6D, 0xAD}));
  const auto start = build(command(FW_CMD_START, 0x0001));
  ASSERT_EQ(start.size(), 8u);
  EXPECT_THAT(start, ElementsAreArray({0x14, 0x6F, 0x18, 0x00, 0x01, 0x00, 0x95, 0x29}));
}

TEST_F(FwCommands, DirectionsCannotBeConfused) {
  EXPECT_NE(FW_CMD_SYNC_BYTE_0, FW_PACKET_SYNC_BYTE_0);
  EXPECT_NE(FW_CMD_SYNC_BYTE_1, FW_PACKET_SYNC_BYTE_1);
  EXPECT_EQ(FW_CMD_SYNC_BYTE_0, static_cast<std::uint8_t>(~FW_PACKET_SYNC_BYTE_0));
  EXPECT_EQ(FW_CMD_SYNC_BYTE_1, static_cast<std::uint8_t>(~FW_PACKET_SYNC_BYTE_1));
  for (unsigned t : {FW_CMD_START, FW_CMD_STOP, FW_CMD_SET_SCAN_PERIOD, FW_CMD_READ_NVM, FW_CMD_WRITE_NVM,
                     FW_CMD_RESET}) {
    EXPECT_GE(t, 8u);
  }
  // An uplink status packet fed to the command parser is skipped whole, never a command.
  fw_status_report_t status{};
  std::array<std::uint8_t, FW_PACKET_MAX_BYTES> up{};
  const int n = fw_packet_build_status(up.data(), up.size(), 7, 1000, &status);
  ASSERT_GT(n, 0);
  EXPECT_TRUE(feed(Bytes(up.begin(), up.begin() + n)).empty());
  EXPECT_EQ(counters().bytes_skipped + parser.count, static_cast<std::uint32_t>(n));
}

TEST_F(FwCommands, ResynchronisesAfterGarbage) {
  Bytes stream{0x00, 0xFF, 0x14, 0x14, 0x6F};  // a lone sync byte, then a sync pair with a bad header:
  stream.push_back(0x2A);                    // version 2
  stream.insert(stream.end(), {0x00, 0x00, 0x00, 0x6F, 0x14});
  const auto real = build(command(FW_CMD_STOP, 42));
  stream.insert(stream.end(), real.begin(), real.end());
  stream.insert(stream.end(), {0x55, 0x14});
  const auto got = feed(stream);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].type, FW_CMD_STOP);
  EXPECT_EQ(got[0].sequence, 42);
  EXPECT_EQ(counters().header_rejected, 1u);
  // Everything but the real packet was skipped or is still buffered (the trailing lone sync byte).
  EXPECT_EQ(counters().bytes_skipped + parser.count + real.size(), stream.size());
  EXPECT_EQ(parser.count, 1u);
}

TEST_F(FwCommands, FindsACommandInsideAFalseCandidate) {
  // A false sync claiming a 60-byte payload: the real command inside it must not be skipped.
  Bytes stream{0x14, 0x6F, 0x18, 60, 0x00, 0x00};
  auto rate = command(FW_CMD_SET_SCAN_PERIOD, 9);
  rate.scan_period_us = 10000;
  const auto real = build(rate);
  stream.insert(stream.end(), real.begin(), real.end());
  stream.resize(stream.size() + 60, 0x00);  // enough to complete the false candidate
  const auto got = feed(stream);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].scan_period_us, 10000);
  EXPECT_EQ(counters().crc_rejected, 1u);
  EXPECT_EQ(counters().accepted, 1u);
}

TEST_F(FwCommands, CorruptedCommandsAreRejectedAndCounted) {
  auto rate = command(FW_CMD_SET_SCAN_PERIOD, 9);
  rate.scan_period_us = 10000;
  const auto good = build(rate);
  std::uint32_t flips = 0;
  for (std::size_t byte = 2; byte < good.size(); ++byte) {  // every bit after the sync word
    for (int bit = 0; bit < 8; ++bit) {
      fw_cmd_parser_reset(&parser);
      auto bad = good;
      bad[byte] ^= static_cast<std::uint8_t>(1u << bit);
      bad.resize(bad.size() + FW_CMD_MAX_BYTES, 0x00);  // flush a length that grew
      const auto got = feed(bad);
      for (const auto& c : got) {
        EXPECT_NE(c.status, FW_ACK_OK) << "byte " << byte << " bit " << bit;
      }
      EXPECT_EQ(counters().accepted, 0u);
      EXPECT_GE(fw_cmd_commands_rejected(&counters()), 1u) << "byte " << byte << " bit " << bit;
      ++flips;
    }
  }
  EXPECT_EQ(flips, 64u);
}

TEST_F(FwCommands, MalformedCommandsWithAGoodCrcGetAStatus) {
  struct Case {
    fw_command_t c;
    int length;
    std::uint8_t status;
  };
  std::vector<Case> cases;
  cases.push_back({command(0x7, 1), -1, FW_ACK_UNKNOWN_COMMAND});  // below the command range
  cases.push_back({command(0x2, 2), -1, FW_ACK_UNKNOWN_COMMAND});  // an uplink type
  cases.push_back({command(0xF, 3), 4, FW_ACK_UNKNOWN_COMMAND});
  cases.push_back({command(FW_CMD_START, 4), 1, FW_ACK_BAD_LENGTH});
  cases.push_back({command(FW_CMD_STOP, 5), 2, FW_ACK_BAD_LENGTH});
  cases.push_back({command(FW_CMD_SET_SCAN_PERIOD, 6), 1, FW_ACK_BAD_LENGTH});
  cases.push_back({command(FW_CMD_READ_NVM, 7), 2, FW_ACK_BAD_LENGTH});
  cases.push_back({command(FW_CMD_WRITE_NVM, 8), 2, FW_ACK_BAD_LENGTH});  // no data byte
  cases.push_back({command(FW_CMD_RESET, 9), 0, FW_ACK_BAD_LENGTH});
  auto c = command(FW_CMD_SET_SCAN_PERIOD, 10);
  c.scan_period_us = 999;
  cases.push_back({c, -1, FW_ACK_BAD_ARGUMENT});
  c.scan_period_us = 50001;
  cases.push_back({c, -1, FW_ACK_BAD_ARGUMENT});
  c = command(FW_CMD_READ_NVM, 11);
  c.nvm_length = 0;
  cases.push_back({c, -1, FW_ACK_BAD_ARGUMENT});
  c.nvm_length = 65;
  cases.push_back({c, -1, FW_ACK_BAD_ARGUMENT});
  c.nvm_offset = FW_NVM_IMAGE_BYTES - 3;
  c.nvm_length = 4;  // one past the end
  cases.push_back({c, -1, FW_ACK_BAD_ARGUMENT});
  c = command(FW_CMD_WRITE_NVM, 12);
  c.nvm_offset = FW_NVM_IMAGE_BYTES - 1;
  c.nvm_length = 2;
  cases.push_back({c, -1, FW_ACK_BAD_ARGUMENT});
  c = command(FW_CMD_RESET, 13);
  c.reset_key = 0x5A;
  cases.push_back({c, -1, FW_ACK_BAD_ARGUMENT});

  Bytes stream;
  for (const auto& k : cases) {
    const auto p = build(k.c, k.length);
    stream.insert(stream.end(), p.begin(), p.end());
  }
  const auto got = feed(stream);
  ASSERT_EQ(got.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(got[i].status, cases[i].status) << i;
    EXPECT_EQ(got[i].sequence, cases[i].c.sequence) << i;  // the ack can name the command
    EXPECT_EQ(got[i].type, cases[i].c.type) << i;
  }
  EXPECT_EQ(counters().accepted, 0u);
  EXPECT_EQ(counters().unknown_rejected, 3u);
  EXPECT_EQ(counters().length_rejected, 6u);
  EXPECT_EQ(counters().argument_rejected, 7u);
  EXPECT_EQ(fw_cmd_commands_received(&counters()), cases.size());
  EXPECT_EQ(fw_cmd_commands_rejected(&counters()), cases.size());
  EXPECT_EQ(counters().bytes_skipped, 0u);
}

TEST_F(FwCommands, BoundaryArgumentsAreAccepted) {
  Bytes stream;
  auto c = command(FW_CMD_SET_SCAN_PERIOD, 1);
  c.scan_period_us = FW_CMD_MIN_SCAN_PERIOD_US;
  auto p = build(c);
  stream.insert(stream.end(), p.begin(), p.end());
  c.scan_period_us = FW_CMD_MAX_SCAN_PERIOD_US;
  p = build(c);
  stream.insert(stream.end(), p.begin(), p.end());
  c = command(FW_CMD_WRITE_NVM, 2);
  c.nvm_offset = FW_NVM_IMAGE_BYTES - FW_CMD_NVM_BLOCK_MAX;
  c.nvm_length = FW_CMD_NVM_BLOCK_MAX;  // the largest packet, ending at the last NVM byte
  p = build(c);
  EXPECT_EQ(p.size(), FW_CMD_MAX_BYTES);
  stream.insert(stream.end(), p.begin(), p.end());
  const auto got = feed(stream);
  ASSERT_EQ(got.size(), 3u);
  for (const auto& g : got) EXPECT_EQ(g.status, FW_ACK_OK);
}

TEST_F(FwCommands, HeaderRejectsVersionAndOversizeLength) {
  auto p = build(command(FW_CMD_START, 1));
  p[2] = 0x08;  // version 0
  feed(p);
  EXPECT_EQ(counters().header_rejected, 1u);
  fw_cmd_parser_reset(&parser);
  Bytes big{0x14, 0x6F, 0x1C, static_cast<std::uint8_t>(FW_CMD_MAX_PAYLOAD_BYTES + 1), 0, 0};
  feed(big);
  EXPECT_EQ(counters().header_rejected, 1u);
  EXPECT_EQ(counters().bytes_skipped, big.size());
}

TEST_F(FwCommands, FullBufferRefusesAPushUntilPolled) {
  // A candidate of the maximum length with a bad CRC fills the buffer exactly.
  Bytes candidate{0x14, 0x6F, 0x1C, static_cast<std::uint8_t>(FW_CMD_MAX_PAYLOAD_BYTES), 0, 0};
  candidate.resize(FW_CMD_MAX_BYTES, 0x00);
  for (std::uint8_t b : candidate) ASSERT_TRUE(fw_cmd_parser_push(&parser, b));
  EXPECT_FALSE(fw_cmd_parser_push(&parser, 0x00));
  fw_command_t c;
  EXPECT_FALSE(fw_cmd_parser_poll(&parser, &c));
  EXPECT_EQ(counters().crc_rejected, 1u);
  EXPECT_TRUE(fw_cmd_parser_push(&parser, 0x00));
}

TEST_F(FwCommands, FindsEveryCommandInRandomGarbage) {
  std::mt19937 random(11);
  Bytes stream;
  std::vector<std::uint16_t> sequences;
  for (int i = 0; i < 200; ++i) {
    const int garbage = static_cast<int>(random() % 40);
    for (int g = 0; g < garbage; ++g) {
      const auto r = random() % 8;  // plenty of sync bytes among the garbage
      stream.push_back(r == 0 ? 0x14 : r == 1 ? 0x6F : static_cast<std::uint8_t>(random()));
    }
    auto c = command(FW_CMD_WRITE_NVM, static_cast<std::uint16_t>(i));
    c.nvm_length = static_cast<std::uint8_t>(1 + random() % 64);
    for (auto& d : c.nvm_data) d = static_cast<std::uint8_t>(random());
    const auto p = build(c);
    stream.insert(stream.end(), p.begin(), p.end());
    sequences.push_back(static_cast<std::uint16_t>(i));
  }
  const auto got = feed(stream);
  std::vector<std::uint16_t> accepted;
  for (const auto& c : got) {
    if (c.status == FW_ACK_OK && c.type == FW_CMD_WRITE_NVM) accepted.push_back(c.sequence);
  }
  EXPECT_EQ(accepted, sequences);
  EXPECT_EQ(counters().bytes_in, stream.size());
}

TEST_F(FwCommands, AckPacketLayout) {
  fw_ack_t ack{};
  ack.command_sequence = 0x1234;
  ack.command_type = FW_CMD_SET_SCAN_PERIOD;
  ack.status = FW_ACK_OK;
  std::array<std::uint8_t, FW_PACKET_MAX_BYTES> p{};
  ASSERT_EQ(fw_ack_build(p.data(), p.size(), 0x0007, 0x00001000, &ack), 16);
  // Pinned in docs/radio-protocol.md, "Acknowledgement".
  EXPECT_THAT(Bytes(p.begin(), p.begin() + 16),
              ElementsAreArray({0xEB, 0x90, 0x13, 0x04, 0x07, 0x00, 0x00, 0x10, 0x00, 0x00, 0x34, 0x12, 0x0A, 0x00,
                                0x20, 0xE8}));
  const std::uint16_t crc = fw_crc16(&p[2], 12);
  EXPECT_EQ(p[14], crc & 0xFF);
  EXPECT_EQ(p[15], crc >> 8);

  const std::array<std::uint8_t, 3> data{0xDE, 0xAD, 0xBF};
  ack.command_type = FW_CMD_READ_NVM;
  ack.nvm_offset = 0x0102;
  ack.data_length = 3;
  ack.data = data.data();
  ASSERT_EQ(fw_ack_build(p.data(), p.size(), 0x0008, 0, &ack), 12 + 9);
  EXPECT_EQ(p[3], 9);
  EXPECT_THAT(Bytes(p.begin() + 10, p.begin() + 19), ElementsAreArray({0x34, 0x12, 0x0B, 0x00, 0x02, 0x01, 0xDE, 0xAD, 0xBF}));
  EXPECT_EQ(fw_crc16(&p[2], 17), p[19] | (p[20] << 8));

  ack.data_length = 65;
  EXPECT_EQ(fw_ack_build(p.data(), p.size(), 0, 0, &ack), FW_ERR_ARG);
  ack.data_length = 3;
  EXPECT_EQ(fw_ack_build(p.data(), 20, 0, 0, &ack), FW_ERR_BUFFER_TOO_SMALL);
  ack.data = nullptr;
  EXPECT_EQ(fw_ack_build(p.data(), p.size(), 0, 0, &ack), FW_ERR_ARG);
}

}  // namespace
