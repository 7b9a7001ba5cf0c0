// fw_main with every module wired in, against the fake HAL (no ZeroMQ): the NVM image at boot, thermal
// zeroing (DAC nulling and the digital remainder), commands with malformed ones rejected and counted,
// the watchdog ending a hang and the next boot reporting it, and sequence numbers wrapping twice. The
// firmware's bytes are read with the harness's decoder (written from the protocol page, not from the
// firmware), so these tests also check that both sides agree.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "fake_hal.hpp"
#include "fw_commands.h"
#include "fw_config.h"
#include "fw_error.h"
#include "fw_fault_flags.h"
#include "fw_main.h"
#include "fw_nvm.h"
#include "fw_thermal_table.h"
#include "fw_watchdog.h"
#include "decoded_uplink.hpp"
#include "hil/radio/decoder.hpp"

namespace {

using hil::harness::DecodedPacket;
using hil::harness::RadioDecoder;
using hil::harness::RadioPacketType;

using Decoded = hil::test::DecodedUplink;
constexpr auto decode = &hil::test::decode_uplink;

std::vector<std::uint8_t> image_of(const fw_nvm_contents_t& contents) {
  std::vector<std::uint8_t> image(FW_NVM_IMAGE_BYTES);
  EXPECT_EQ(fw_nvm_serialise(&contents, image.data(), image.size()), static_cast<int>(FW_NVM_IMAGE_BYTES));
  image.resize(1024, 0xFF);  // the rest of the flash page, erased
  return image;
}

// Temperature code of the LM335 chain at T (the nominal chain, docs/firmware.md).
std::uint16_t thermal_code(double t_c) {
  const double v_adc = 2.5 + 10.0 * (0.010 * (t_c - 25.0));
  return static_cast<std::uint16_t>(std::floor(v_adc * 4096.0 / 5.0));
}

constexpr std::uint16_t kGyroCode = 2048;

fake_hal::Scan steady_scan(std::uint32_t index, std::uint16_t temperature_code) {
  fake_hal::Scan scan{};
  for (std::size_t c = 0; c < scan.size(); ++c) scan[c] = static_cast<std::uint16_t>(2048 + ((index + c) % 3));  // alive
  for (std::size_t g = 3; g < 6; ++g) scan[g] = kGyroCode;
  scan[6] = temperature_code;
  return scan;
}

class FwIntegration : public ::testing::Test {
 protected:
  void SetUp() override { fake_hal::reset(); }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }
  fake_hal::Device& dev() { return fake_hal::device(); }
};

TEST_F(FwIntegration, AValidImageBootsCleanACorruptOrBlankOneOnNominalValuesWithTheFlag) {
  fw_nvm_contents_t contents;
  fw_nvm_nominal(&contents);
  const auto good = image_of(contents);
  auto corrupt = good;
  corrupt[150] ^= 0x01;
  for (const auto& [image, flagged] : {std::pair{good, false}, std::pair{corrupt, true},
                                       std::pair{std::vector<std::uint8_t>(1024, 0xFF), true}}) {
    fake_hal::reset().nvm = image;
    dev().events_before_stop = 200;
    ASSERT_EQ(fw_main(), FW_OK) << "never stops on a bad image";
    const Decoded d = decode(dev().uart_bytes);
    ASSERT_EQ(d.statuses.size(), 1u);
    EXPECT_EQ((d.statuses[0].fault_flags & FW_FAULT_NVM_INVALID) != 0, flagged);
    EXPECT_EQ(d.counters.sequence_gaps, 0u);
  }
}

TEST_F(FwIntegration, ThermalZeroingNullsEachGyroWithTheDacAndSubtractsTheRemainder) {
  // A table: no offset at 20 °C, at 40 °C +20 mV on x, -20 mV on y, +400 mV on z; at 30 °C half of it,
  // and z beyond the DAC's -150 .. +148.8 mV: saturated.
  fw_nvm_contents_t contents;
  fw_nvm_nominal(&contents);
  contents.thermal.count = 2;
  contents.thermal.points[0] = {20.0f, {0.0f, 0.0f, 0.0f}};
  contents.thermal.points[1] = {40.0f, {0.020f, -0.020f, 0.400f}};
  fake_hal::reset().nvm = image_of(contents);
  const std::uint16_t t_code = thermal_code(30.0);
  dev().scan_codes = [t_code](std::uint32_t i) { return steady_scan(i, t_code); };
  dev().events_before_stop = 400;
  ASSERT_EQ(fw_main(), FW_OK);

  // What the firmware should have done, from the module's own arithmetic at the temperature it read.
  fw_thermal_params_t params;
  fw_thermal_default_params(&params);
  fw_thermal_zeroing_t expected;
  ASSERT_EQ(fw_thermal_zeroing(&contents.thermal, &params, t_code, &expected), FW_OK);
  EXPECT_EQ(expected.gyro[0].dac_code, 137);  // +10 mV / 1.172 mV = 8.5 codes
  EXPECT_EQ(expected.gyro[2].dac_code, 255);
  // Boot: mid codes; first status (scan 200): the three trims.
  ASSERT_EQ(dev().dac_writes.size(), 6u);
  for (std::uint8_t g = 0; g < 3; ++g) {
    EXPECT_EQ(dev().dac_writes[g], std::make_pair(g, std::uint8_t{FW_DAC_MID_CODE}));
    EXPECT_EQ(dev().dac_writes[3 + g], std::make_pair(g, expected.gyro[g].dac_code));
  }
  const Decoded d = decode(dev().uart_bytes);
  ASSERT_EQ(d.statuses.size(), 2u);
  EXPECT_EQ(d.statuses[0].fault_flags & FW_FAULT_THERMAL_SATURATED, FW_FAULT_THERMAL_SATURATED) << "z";
  EXPECT_EQ(d.statuses[0].fault_flags & FW_FAULT_NVM_INVALID, 0u);
  EXPECT_EQ(d.statuses[0].dac_codes, (std::array<std::uint8_t, 3>{137, expected.gyro[1].dac_code, 255}));
  // From the first scan on, each gyro code minus its remainder: before the first status against the DACs'
  // mid codes (the boot-time zeroing is digital only, so it does not disturb the chain), after it against
  // the trims.
  const float lsb_v = params.adc_reference_v / static_cast<float>(1u << 12);
  std::array<float, 3> boot_remainder{};
  for (std::size_t g = 0; g < 3; ++g) boot_remainder[g] = (expected.lookup.gyro_offset_v[g] - 0.0f) * params.gain / lsb_v;
  bool before = true;
  std::size_t checked = 0;
  for (const auto& p : d.packets) {
    if (p.type == RadioPacketType::status) {
      before = before && p.sequence == 0;  // the boot marker (sequence 0) comes before any zeroing
      continue;
    }
    const auto samples = hil::harness::parse_samples(p);
    ASSERT_TRUE(samples.has_value());
    for (const auto& scan : samples->scans) {
      for (std::size_t g = 0; g < 3; ++g) {
        const std::uint16_t want = fw_thermal_correct_code(kGyroCode, before ? boot_remainder[g] : expected.gyro[g].remainder_codes);
        EXPECT_EQ(scan[3 + g], want) << g;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_NE(fw_thermal_correct_code(kGyroCode, expected.gyro[0].remainder_codes), kGyroCode) << "a remainder to take";
}

std::vector<std::uint8_t> command(std::uint8_t type, std::uint16_t sequence, std::vector<std::uint8_t> payload) {
  return hil::harness::encode_command(type, sequence, payload);
}

TEST_F(FwIntegration, CommandsAreExecutedAcknowledgedAndMalformedOnesRejectedAndCounted) {
  std::vector<std::vector<std::uint8_t>> stream = {
      command(FW_CMD_STOP, 1, {}),
      command(FW_CMD_SET_SCAN_PERIOD, 2, {0x10, 0x27}),  // 10000 us, while stopped: OK
      command(FW_CMD_SET_SCAN_PERIOD, 3, {0xE8, 0x03}),  // 1 kHz: 14.3 kB/s, more than 57600 baud: refused
      command(FW_CMD_START, 4, {}),
      command(FW_CMD_READ_NVM, 5, {0x00, 0x00, 4}),
      command(FW_CMD_RESET, 6, {0x00}),                  // wrong key: bad argument
      command(FW_CMD_START, 7, {0x01}),                  // payload on a command without one: bad length
      command(0x7, 8, {}),                               // unknown type
  };
  auto bad_crc = command(FW_CMD_STOP, 9, {});
  bad_crc.back() ^= 0xFF;
  stream.push_back(bad_crc);
  stream.push_back({0x14, 0x6F, 0x29, 0x00, 0x09, 0x00, 0x00, 0x00});  // version 2: header reject
  stream.push_back({0x14, 0x6F, 0x18, 0x50, 0x0A, 0x00});              // N = 80 > 66: header reject
  std::vector<std::uint8_t> nvm(1024, 0xFF);
  nvm[0] = 0xAB, nvm[1] = 0xCD, nvm[2] = 0xEF, nvm[3] = 0x01;
  dev().nvm = nvm;
  dev().events_before_stop = 600;
  dev().on_event = [stream](fake_hal::Device& d, std::uint32_t event) {
    if (event == 10) {
      for (const auto& packet : stream) d.uart_rx.insert(d.uart_rx.end(), packet.begin(), packet.end());
    }
    d.deliver_scan();
  };
  ASSERT_EQ(fw_main(), FW_OK);
  const Decoded d = decode(dev().uart_bytes);
  ASSERT_EQ(d.acks.size(), 8u) << "one per CRC-good command, none for a bad CRC or header";
  const std::uint8_t want[8] = {FW_ACK_OK,           FW_ACK_OK,         FW_ACK_REFUSED,    FW_ACK_OK,
                                FW_ACK_OK,           FW_ACK_BAD_ARGUMENT, FW_ACK_BAD_LENGTH, FW_ACK_UNKNOWN_COMMAND};
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(d.acks[i].command_sequence, i + 1);
    EXPECT_EQ(d.acks[i].status, want[i]) << i;
  }
  EXPECT_EQ(d.acks[4].data, (std::vector<std::uint8_t>{0xAB, 0xCD, 0xEF, 0x01})) << "the NVM as read at boot";
  EXPECT_EQ(dev().scan_period_us, 10000u);
  ASSERT_FALSE(d.statuses.empty());
  const auto& last = d.statuses.back();
  EXPECT_EQ(last.commands_received, 8u);
  EXPECT_EQ(last.commands_rejected, 6u) << "bad argument, bad length, unknown, CRC, two headers";
  EXPECT_EQ(last.scan_period_us, 10000u);
  EXPECT_EQ(last.state & 1u, 1u);
  EXPECT_EQ(d.counters.sequence_gaps, 0u);
}

TEST_F(FwIntegration, AHangStopsTheKicksTheWatchdogResetsAndTheNextBootReportsIt) {
  dev().events_before_stop = 2000;
  dev().on_event = [](fake_hal::Device& d, std::uint32_t event) {
    if (event == 300) {
      const auto test = hil::harness::encode_command(FW_CMD_WATCHDOG_TEST, 42, std::vector<std::uint8_t>{FW_CMD_WATCHDOG_TEST_KEY});
      d.uart_rx.insert(d.uart_rx.end(), test.begin(), test.end());
    }
    d.deliver_scan();
  };
  ASSERT_EQ(fw_main(), FW_OK);
  EXPECT_EQ(dev().watchdog_timeout_us, FW_WATCHDOG_TIMEOUT_US);
  ASSERT_FALSE(dev().watchdog_kicks_ns.empty());
  // Kicked at every drained scan until the hang (scan 300 at event 300), then never again.
  EXPECT_EQ(dev().watchdog_kicks_ns.back(), dev().scan_times_ns[299]);
  EXPECT_EQ(dev().watchdog_expired_at_ns, dev().watchdog_kicks_ns.back() + FW_WATCHDOG_TIMEOUT_US * 1000ull);
  const Decoded first = decode(dev().uart_bytes);
  ASSERT_EQ(first.acks.size(), 1u);
  EXPECT_EQ(first.acks[0].status, FW_ACK_OK) << "acknowledged before the hang";
  const std::uint16_t last_sequence = first.packets.back().sequence;

  // The MCU comes back from the watchdog reset: retained RAM and NVM kept.
  fake_hal::warm_reset(HAL_RESET_WATCHDOG).events_before_stop = 200;
  ASSERT_EQ(fw_main(), FW_OK);
  const Decoded second = decode(dev().uart_bytes);
  ASSERT_EQ(second.boot_markers.size(), 1u);
  EXPECT_EQ(second.packets.front().type, RadioPacketType::status) << "the boot marker comes first";
  EXPECT_EQ(second.boot_markers[0].resets, 1u) << "and already says why the unit booted";
  EXPECT_EQ(second.boot_markers[0].reset_cause, HAL_RESET_WATCHDOG);
  ASSERT_EQ(second.statuses.size(), 1u);
  EXPECT_EQ(second.statuses[0].fault_flags & FW_FAULT_WATCHDOG_RESET, FW_FAULT_WATCHDOG_RESET);
  EXPECT_EQ(second.statuses[0].reset_cause, HAL_RESET_WATCHDOG);
  EXPECT_EQ(second.statuses[0].resets, 1u);
  EXPECT_EQ(second.packets.front().sequence, static_cast<std::uint16_t>(last_sequence + 1)) << "no restart at 0";

  // A power-up forgets both.
  fake_hal::reset().events_before_stop = 200;
  ASSERT_EQ(fw_main(), FW_OK);
  const Decoded third = decode(dev().uart_bytes);
  EXPECT_EQ(third.packets.front().sequence, 0u);
  EXPECT_EQ(third.statuses.at(0).resets, 0u);
  EXPECT_EQ(third.statuses.at(0).fault_flags & FW_FAULT_WATCHDOG_RESET, 0u);
}

TEST_F(FwIntegration, AStuckAndARailedChannelAreFlaggedInTheStatusPackets) {
  // Live channels change by a few codes per scan; acc_y freezes at scan 150, gyro_z sits at the high
  // rail from scan 500. Status packets at scans 200, 400, 600.
  dev().events_before_stop = 600;
  dev().scan_codes = [](std::uint32_t i) {
    fake_hal::Scan scan = steady_scan(i, thermal_code(25.0));
    scan[6] = static_cast<std::uint16_t>(thermal_code(25.0) + (i % 2));
    for (std::size_t g = 3; g < 6; ++g) scan[g] = static_cast<std::uint16_t>(2048 + ((i + g) % 3));
    if (i >= 150) scan[1] = 2100;
    if (i >= 500) scan[5] = 4095;
    return scan;
  };
  ASSERT_EQ(fw_main(), FW_OK);
  const Decoded d = decode(dev().uart_bytes);
  ASSERT_EQ(d.statuses.size(), 3u);
  const std::uint16_t plausibility = FW_FAULT_PLAUSIBILITY | FW_FAULT_STUCK | FW_FAULT_RAIL | FW_FAULT_OUT_OF_RANGE |
                                     FW_FAULT_NOISY | FW_FAULT_CHANNEL_MASK;
  EXPECT_EQ(d.statuses[0].fault_flags & plausibility, 0u) << "all channels alive";
  EXPECT_EQ(d.statuses[1].fault_flags & plausibility, FW_FAULT_PLAUSIBILITY | FW_FAULT_STUCK | FW_FAULT_CHANNEL(1))
      << "acc_y stuck for 200 scans at scan 349";
  const std::uint16_t third = d.statuses[2].fault_flags;
  EXPECT_EQ(third & (FW_FAULT_STUCK | FW_FAULT_RAIL | FW_FAULT_OUT_OF_RANGE),
            FW_FAULT_STUCK | FW_FAULT_RAIL | FW_FAULT_OUT_OF_RANGE);
  EXPECT_EQ(third & FW_FAULT_CHANNEL_MASK, FW_FAULT_CHANNEL(1) | FW_FAULT_CHANNEL(5));
}

TEST_F(FwIntegration, SequenceNumbersWrapTwiceAndTheDecoderSeesNoFalseGap) {
  // 2 · 65536 + 1000 packets: 4 scans each plus one status per 200 scans, fed to the decoder as they go.
  RadioDecoder decoder;
  std::uint64_t wraps = 0, packets = 0;
  int previous = -1;
  dev().events_before_stop = 4 * (2 * 65536 + 1000);
  dev().on_event = [&](fake_hal::Device& d, std::uint32_t) {
    d.deliver_scan();
    decoder.feed(d.uart_bytes);
    d.uart_bytes.clear();
    for (const auto& p : decoder.take_packets()) {
      if (previous >= 0 && p.sequence < previous) ++wraps;
      previous = p.sequence;
      ++packets;
    }
  };
  ASSERT_EQ(fw_main(), FW_OK);
  decoder.feed(dev().uart_bytes);
  decoder.finish();
  packets += decoder.take_packets().size();
  fw_counters_t counters{};
  fw_read_counters(&counters);
  EXPECT_EQ(wraps, 2u);
  EXPECT_EQ(packets, counters.packets_built);
  EXPECT_EQ(decoder.counters().sequence_gaps, 0u);
  EXPECT_EQ(decoder.counters().duplicates, 0u);
  EXPECT_EQ(decoder.counters().bytes_skipped, 0u);
}

}  // namespace
