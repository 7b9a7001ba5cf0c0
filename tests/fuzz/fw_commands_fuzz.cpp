// Fuzz target: the firmware's downlink command parser (firmware-under-test/src/fw_commands.c, built for
// the host) on arbitrary bytes, pushed one at a time as the UART receive path does. Checks, besides the
// sanitizers and the firmware's own assertions: a push after a drained poll always succeeds; the
// counters add up (every byte fed is skipped, in a decoded command or still buffered; every decoded
// command is counted once by its status); an accepted command's arguments are in range; and its
// acknowledgement, built by the firmware, is read back unchanged by the PC side's decoder.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <vector>

#include "fuzz_support.hpp"
#include "fw_commands.h"
#include "hil/radio/decoder.hpp"

extern "C" void hal_assert_failed(const char* file, int line, const char* expression) {
  hil_fuzz::fail(std::string("firmware assertion ") + file + ":" + std::to_string(line) + ": " + expression);
}

namespace {

std::size_t payload_bytes_of(const fw_command_t& c) {
  switch (c.type) {
    case FW_CMD_SET_SCAN_PERIOD: return 2;
    case FW_CMD_READ_NVM: return 3;
    case FW_CMD_WRITE_NVM: return 2u + c.nvm_length;
    case FW_CMD_RESET:
    case FW_CMD_WATCHDOG_TEST: return 1;
    default: return 0;
  }
}

void check_accepted(const fw_command_t& c) {
  switch (c.type) {
    case FW_CMD_START:
    case FW_CMD_STOP: break;
    case FW_CMD_SET_SCAN_PERIOD:
      HIL_FUZZ_CHECK(c.scan_period_us >= FW_CMD_MIN_SCAN_PERIOD_US && c.scan_period_us <= FW_CMD_MAX_SCAN_PERIOD_US,
                     "an accepted scan period out of range");
      break;
    case FW_CMD_READ_NVM:
    case FW_CMD_WRITE_NVM:
      HIL_FUZZ_CHECK(c.nvm_length >= 1 && c.nvm_length <= FW_CMD_NVM_BLOCK_MAX, "an accepted NVM length out of range");
      HIL_FUZZ_CHECK(static_cast<std::uint32_t>(c.nvm_offset) + c.nvm_length <= FW_CMD_NVM_AREA_BYTES,
                     "an accepted NVM range beyond the image");
      break;
    case FW_CMD_RESET: HIL_FUZZ_CHECK(c.reset_key == FW_CMD_RESET_KEY, "a reset accepted without its key"); break;
    case FW_CMD_WATCHDOG_TEST:
      HIL_FUZZ_CHECK(c.reset_key == FW_CMD_WATCHDOG_TEST_KEY, "a watchdog test accepted without its key");
      break;
    default: hil_fuzz::fail("an unknown command type accepted");
  }
}

// The firmware's acknowledgement of c, through the harness's decoder and ack parser.
void check_ack_round_trip(const fw_command_t& c, std::uint16_t uplink_sequence) {
  std::uint8_t data[FW_CMD_NVM_BLOCK_MAX];
  for (std::size_t i = 0; i < sizeof data; ++i) data[i] = static_cast<std::uint8_t>(i * 37u + c.sequence);
  fw_ack_t ack{};
  ack.command_sequence = c.sequence;
  ack.command_type = c.type;
  ack.status = c.status;
  if (c.type == FW_CMD_READ_NVM && c.status == FW_ACK_OK) {
    ack.nvm_offset = c.nvm_offset;
    ack.data_length = c.nvm_length;
    ack.data = data;
  }
  std::vector<std::uint8_t> packet(hil::harness::kRadioMaxPacketBytes);
  const int n = fw_ack_build(packet.data(), packet.size(), uplink_sequence, 0x01020304u, &ack);
  HIL_FUZZ_CHECK(n > 0, "fw_ack_build refused the acknowledgement of a decoded command: " + std::to_string(n));
  packet.resize(static_cast<std::size_t>(n));
  hil::harness::RadioDecoder decoder;
  decoder.feed(packet);
  decoder.finish();
  const auto packets = decoder.take_packets();
  HIL_FUZZ_CHECK(packets.size() == 1, "the PC side did not decode the firmware's acknowledgement");
  const auto parsed = hil::harness::parse_ack(packets[0]);
  HIL_FUZZ_CHECK(parsed.has_value(), "the PC side did not parse the firmware's acknowledgement");
  HIL_FUZZ_CHECK(parsed->command_sequence == c.sequence && parsed->command_type == c.type && parsed->status == c.status,
                 "the acknowledgement's fields changed on the way");
  HIL_FUZZ_CHECK(parsed->data == std::vector<std::uint8_t>(data, data + ack.data_length),
                 "the acknowledgement's NVM data changed on the way");
  if (ack.data_length > 0) HIL_FUZZ_CHECK(parsed->nvm_offset == c.nvm_offset, "the NVM offset changed on the way");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fw_cmd_parser_t parser;
  fw_cmd_parser_reset(&parser);
  std::uint64_t command_bytes = 0, decoded = 0;
  std::uint16_t uplink_sequence = 0;
  for (std::size_t i = 0; i < size; ++i) {
    HIL_FUZZ_CHECK(fw_cmd_parser_push(&parser, data[i]), "a push after a drained poll was refused");
    for (;;) {
      const std::uint64_t held_before = parser.count + parser.counters.bytes_skipped;
      fw_command_t c;
      if (!fw_cmd_parser_poll(&parser, &c)) break;
      ++decoded;
      // The bytes the command took: buffered before, neither skipped nor still buffered after.
      const std::uint64_t taken = held_before - (parser.count + parser.counters.bytes_skipped);
      HIL_FUZZ_CHECK(taken >= FW_CMD_BYTES(0) && taken <= FW_CMD_MAX_BYTES,
                     "a decoded command of " + std::to_string(taken) + " bytes");
      command_bytes += taken;
      HIL_FUZZ_CHECK(c.status <= FW_ACK_BAD_ARGUMENT, "the parser produced an execution status");
      if (c.status == FW_ACK_OK) {
        check_accepted(c);
        HIL_FUZZ_CHECK(taken == FW_CMD_BYTES(payload_bytes_of(c)), "an accepted command's length disagrees with its type");
      }
      check_ack_round_trip(c, uplink_sequence++);
    }
  }
  const fw_cmd_counters_t& k = *fw_cmd_parser_counters(&parser);
  HIL_FUZZ_CHECK(k.bytes_in == size, "bytes_in is not the number of bytes pushed");
  HIL_FUZZ_CHECK(k.bytes_skipped + command_bytes + parser.count == k.bytes_in,
                 "bytes skipped, in commands and still buffered do not add up to the bytes pushed");
  HIL_FUZZ_CHECK(parser.count < FW_CMD_MAX_BYTES, "a full buffer left after a drained poll");
  HIL_FUZZ_CHECK(k.accepted + k.unknown_rejected + k.length_rejected + k.argument_rejected == decoded,
                 "decoded commands not counted once each by status");
  HIL_FUZZ_CHECK(fw_cmd_commands_received(&k) == decoded, "commands received is not the CRC-good packets");
  HIL_FUZZ_CHECK(fw_cmd_commands_rejected(&k) ==
                     k.header_rejected + k.crc_rejected + k.unknown_rejected + k.length_rejected + k.argument_rejected,
                 "commands rejected is not the sum of the rejections");
  return 0;
}
