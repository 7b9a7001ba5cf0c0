// fw_main against a scripted fake HAL: cadence, sequence numbers, DAC trims, overflow and overrun
// accounting, and the rule that the UART never carries a partial packet.
#include <array>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "fake_hal.hpp"
#include "fw_config.h"
#include "fw_crc16.h"
#include "fw_crc32.h"
#include "fw_fault_flags.h"
#include "fw_error.h"
#include "fw_main.h"
#include "fw_pack12.h"
#include "fw_packet.h"

namespace {

struct Packet {
  std::uint8_t type = 0;
  std::uint16_t sequence = 0;
  std::uint32_t device_time_us = 0;
  std::vector<std::uint8_t> payload;
};

struct Stream {
  std::vector<Packet> packets;
  std::size_t trailing_bytes = 0;  // an unfinished packet at the end (still being transmitted)
};

std::uint32_t u32_le(const std::uint8_t* b) {
  return b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
}
std::uint16_t u16_le(const std::uint8_t* b) { return static_cast<std::uint16_t>(b[0] | (b[1] << 8)); }

// Splits UART bytes into packets; fails the test on anything that is not a valid packet start, so a
// partial packet or a byte of garbage anywhere but at the very end is caught.
Stream split_packets(const std::vector<std::uint8_t>& bytes) {
  Stream stream;
  std::size_t offset = 0;
  while (offset < bytes.size()) {
    const std::size_t left = bytes.size() - offset;
    const std::uint8_t* p = bytes.data() + offset;
    if (left < 4 || left < FW_PACKET_BYTES(p[3])) {
      stream.trailing_bytes = left;
      break;
    }
    EXPECT_EQ(p[0], FW_PACKET_SYNC_BYTE_0) << "at offset " << offset;
    EXPECT_EQ(p[1], FW_PACKET_SYNC_BYTE_1) << "at offset " << offset;
    const std::size_t n = p[3];
    EXPECT_EQ(u16_le(p + 10 + n), fw_crc16(p + 2, 8 + n)) << "at offset " << offset;
    if (::testing::Test::HasFailure()) {
      break;
    }
    stream.packets.push_back(
        {static_cast<std::uint8_t>(p[2]), u16_le(p + 4), u32_le(p + 6), {p + 10, p + 10 + n}});
    offset += FW_PACKET_BYTES(n);
  }
  return stream;
}

constexpr std::uint8_t kSamples = (FW_PACKET_FORMAT_VERSION << 4) | FW_PACKET_TYPE_SAMPLES;
constexpr std::uint8_t kStatus = (FW_PACKET_FORMAT_VERSION << 4) | FW_PACKET_TYPE_STATUS;

// The boot marker every boot sends first (docs/radio-protocol.md, "Boot marker"): checked, then removed
// so that the tests below see the packets that follow it.
void expect_and_drop_boot_marker(Stream& stream) {
  ASSERT_FALSE(stream.packets.empty());
  const Packet& marker = stream.packets.front();
  EXPECT_EQ(marker.type, kStatus);
  EXPECT_EQ(marker.sequence, 0u);
  ASSERT_EQ(marker.payload.size(), FW_STATUS_PAYLOAD_BYTES);
  EXPECT_EQ(marker.payload[35], FW_STATUS_STATE_TRANSMITTING | FW_STATUS_STATE_BOOT);
  EXPECT_EQ(u32_le(marker.payload.data() + 18), 0u) << "uptime";
  EXPECT_EQ(u16_le(marker.payload.data() + 41), 0u) << "no sample packets yet";
  stream.packets.erase(stream.packets.begin());
}

fw_counters_t read_counters() {
  fw_counters_t counters{};
  fw_read_counters(&counters);
  return counters;
}

std::vector<fake_hal::Scan> scans_of(const Packet& packet) {
  const std::size_t count = packet.payload.at(0);
  std::vector<fake_hal::Scan> scans(count);
  for (std::size_t s = 0; s < count; ++s) {
    for (std::size_t c = 0; c < HAL_ADC_CHANNELS; ++c) {
      scans[s][c] = fw_pack12_get(packet.payload.data() + 3, s * HAL_ADC_CHANNELS + c);
    }
  }
  return scans;
}

class FwMain : public ::testing::Test {
 protected:
  void SetUp() override { fake_hal::reset(); }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }
  fake_hal::Device& dev() { return fake_hal::device(); }
};

TEST_F(FwMain, WritesDacMidCodesThenStartsTheScanTimer) {
  dev().events_before_stop = 0;
  EXPECT_EQ(fw_main(), FW_OK);
  EXPECT_EQ(dev().init_calls, 1);
  ASSERT_EQ(dev().dac_writes.size(), HAL_DAC_CHANNELS);
  for (std::uint8_t channel = 0; channel < HAL_DAC_CHANNELS; ++channel) {
    EXPECT_EQ(dev().dac_writes[channel], std::make_pair(channel, std::uint8_t{FW_DAC_MID_CODE}));
  }
  EXPECT_EQ(dev().scan_period_us, FW_SCAN_PERIOD_US);
  EXPECT_NE(dev().isr, nullptr);
  Stream stream = split_packets(dev().uart_bytes);
  EXPECT_EQ(stream.packets.size(), 1u) << "only the boot marker, before any scan";
  expect_and_drop_boot_marker(stream);
}

TEST_F(FwMain, OneSamplePacketPerFourScansWithIncrementingSequence) {
  dev().events_before_stop = 40;  // one scan per event
  ASSERT_EQ(fw_main(), FW_OK);
  Stream stream = split_packets(dev().uart_bytes);
  EXPECT_EQ(stream.trailing_bytes, 0u);
  expect_and_drop_boot_marker(stream);
  ASSERT_EQ(stream.packets.size(), 10u);
  EXPECT_EQ(dev().uart_bytes.size(), 59u + 10u * 57u);
  for (std::size_t i = 0; i < stream.packets.size(); ++i) {
    const Packet& packet = stream.packets[i];
    EXPECT_EQ(packet.type, kSamples);
    EXPECT_EQ(packet.sequence, i + 1) << "after the boot marker's 0";
    EXPECT_EQ(packet.payload.size(), 45u);
    EXPECT_EQ(packet.payload[0], FW_SCANS_PER_PACKET);
    EXPECT_EQ(u16_le(&packet.payload[1]), FW_SCAN_PERIOD_US);
    EXPECT_EQ(packet.device_time_us, dev().scan_times_ns[4 * i] / 1000u) << "time of the first scan";
    const auto scans = scans_of(packet);
    for (std::size_t s = 0; s < scans.size(); ++s) {
      EXPECT_EQ(scans[s], fake_hal::pattern_scan(static_cast<std::uint32_t>(4 * i + s)));
    }
  }
  const fw_counters_t counters = read_counters();
  EXPECT_EQ(counters.scans_accepted, 40u);
  EXPECT_EQ(counters.packets_sent, 11u);
  EXPECT_EQ(counters.tx_bytes_written, 59u + 570u);
}

TEST_F(FwMain, OneStatusPacketPerTwoHundredScans) {
  dev().events_before_stop = 400;
  ASSERT_EQ(fw_main(), FW_OK);
  Stream stream = split_packets(dev().uart_bytes);
  expect_and_drop_boot_marker(stream);
  ASSERT_EQ(stream.packets.size(), 102u);
  for (std::size_t i = 0; i < stream.packets.size(); ++i) {
    EXPECT_EQ(stream.packets[i].sequence, i + 1) << "one counter for all types";
    EXPECT_EQ(stream.packets[i].type, (i == 50 || i == 101) ? kStatus : kSamples) << i;
  }
  const Packet& first_status = stream.packets[50];
  ASSERT_EQ(first_status.payload.size(), FW_STATUS_PAYLOAD_BYTES);
  const std::uint8_t* s = first_status.payload.data();
  EXPECT_EQ(u32_le(s + 0), 51u) << "packets enqueued before this one: the boot marker and 50 sample packets";
  EXPECT_EQ(u32_le(s + 4), 0u);
  EXPECT_EQ(u32_le(s + 8), 0u);
  EXPECT_EQ(u16_le(s + 12) & FW_FAULT_NVM_INVALID, FW_FAULT_NVM_INVALID) << "the fake's NVM is erased";
  EXPECT_EQ(u16_le(s + 12) & FW_FAULT_WATCHDOG_RESET, 0u) << "a power-up";
  EXPECT_EQ(u16_le(s + 14), fake_hal::pattern_scan(199)[FW_CHANNEL_TEMPERATURE]);
  EXPECT_EQ(s[16], FW_VERSION_MAJOR);
  EXPECT_EQ(s[17], FW_VERSION_MINOR);
  EXPECT_EQ(u32_le(s + 18), (dev().scan_times_ns[199] - 1'000'000'000u) / 1'000'000u) << "uptime, ms";
  EXPECT_EQ(u16_le(s + 22), 3700u) << "battery, mV";
  EXPECT_EQ(u32_le(s + 24), 0u) << "commands received";
  EXPECT_EQ(u32_le(s + 28), 0u) << "commands rejected";
  EXPECT_EQ(u16_le(s + 32), 0u) << "resets";
  EXPECT_EQ(s[34], HAL_RESET_POWER_ON);
  EXPECT_EQ(s[35], FW_STATUS_STATE_TRANSMITTING);
  EXPECT_EQ(u16_le(s + 36), FW_SCAN_PERIOD_US);
  EXPECT_EQ(s[38], FW_DAC_MID_CODE) << "nominal table: no trim";
  EXPECT_EQ(u16_le(s + 41), 50u) << "sample packets since the previous status";
  std::uint32_t crc = FW_CRC32_INIT;
  for (std::size_t i = 0; i < 50; ++i) {
    crc = fw_crc32_update(crc, stream.packets[i].payload.data(), stream.packets[i].payload.size());
  }
  EXPECT_EQ(u32_le(s + 43), fw_crc32_final(crc)) << "end-to-end check over the sample payloads";
  EXPECT_EQ(first_status.device_time_us, dev().scan_times_ns[199] / 1000u) << "now, at the 200th scan";
  EXPECT_EQ(u32_le(stream.packets[101].payload.data()), 102u);
}

TEST_F(FwMain, FullTransmitQueueDropsWholePacketsAndCountsThem) {
  // The line stalls for 300 scans: the 64-byte FIFO and the 1024-byte queue fill, later packets are
  // dropped. Then the line drains and 100 more scans go out, the last with a status packet, and the
  // line gets time to send everything.
  dev().uart_fifo_bytes = 64;
  dev().events_before_stop = 300 + 50 + 100 + 50;
  dev().on_event = [](fake_hal::Device& d, std::uint32_t event) {
    d.uart_drain_bytes_per_event = event < 300 ? 0 : 64;  // 64 B per 5 ms: faster than production
    if (event < 300 || (event >= 350 && event < 450)) {
      d.deliver_scan();
    }
  };
  ASSERT_EQ(fw_main(), FW_OK);
  const fw_counters_t counters = read_counters();
  const Stream stream = split_packets(dev().uart_bytes);
  EXPECT_EQ(stream.trailing_bytes, 0u) << "everything was drained";
  EXPECT_GT(counters.tx_overflows, 0u);
  EXPECT_EQ(counters.packets_built, 1u + 400u / 4u + 2u) << "the boot marker, samples, two status packets";
  EXPECT_EQ(counters.packets_sent + counters.tx_overflows, counters.packets_built);
  EXPECT_EQ(stream.packets.size(), counters.packets_sent);
  EXPECT_EQ(counters.tx_bytes_written, dev().uart_bytes.size());

  // Each dropped packet left exactly one hole in the sequence numbers.
  std::uint32_t missing = stream.packets.front().sequence;
  for (std::size_t i = 1; i < stream.packets.size(); ++i) {
    missing += static_cast<std::uint16_t>(stream.packets[i].sequence - stream.packets[i - 1].sequence) - 1u;
  }
  missing += counters.packets_built - 1u - stream.packets.back().sequence;
  EXPECT_EQ(missing, counters.tx_overflows);

  // The queue held 1024 / 57 = 17 packets and the FIFO 64 bytes: about 18 got through the stall (the
  // boot marker left before it began; the stall's packets are sequence 1 .. 76).
  std::size_t sent_during_stall = 0;
  for (const Packet& packet : stream.packets) {
    sent_during_stall += packet.type == kSamples && packet.sequence < 300 / 4 + 2 ? 1 : 0;
  }
  EXPECT_EQ(sent_during_stall, (FW_TX_QUEUE_BYTES + 64u) / 57u);

  // The last status packet reports the overflows, all of which happened before it.
  const Packet& status = stream.packets.back();
  ASSERT_EQ(status.type, kStatus);
  EXPECT_EQ(u32_le(status.payload.data() + 4), counters.tx_overflows);
  EXPECT_EQ(u32_le(status.payload.data() + 0), counters.packets_sent - 1u);
}

TEST_F(FwMain, SlowUartWritesPiecesButKeepsPacketsWhole) {
  dev().uart_fifo_bytes = 16;
  dev().uart_drain_bytes_per_event = 16;  // 3200 B/s: more than 2880 B/s of traffic
  dev().events_before_stop = 400 + 40;
  dev().on_event = [](fake_hal::Device& d, std::uint32_t event) {
    if (event < 400) {
      d.deliver_scan();
    }
  };
  ASSERT_EQ(fw_main(), FW_OK);
  const Stream stream = split_packets(dev().uart_bytes);
  EXPECT_EQ(stream.trailing_bytes, 0u);
  EXPECT_EQ(stream.packets.size(), 1u + 102u) << "the boot marker, 100 sample and 2 status packets";
  EXPECT_EQ(read_counters().tx_overflows, 0u);
}

TEST_F(FwMain, FullScanRingLosesAndCountsScans) {
  // The main loop gets no event while 40 scans arrive: the ring keeps the first FW_SCAN_RING.
  dev().events_before_stop = 1 + 200;
  dev().on_event = [](fake_hal::Device& d, std::uint32_t event) {
    const int scans = event == 0 ? 40 : 1;
    for (int i = 0; i < scans; ++i) d.deliver_scan();
  };
  ASSERT_EQ(fw_main(), FW_OK);
  const fw_counters_t counters = read_counters();
  EXPECT_EQ(counters.adc_overruns, 40u - FW_SCAN_RING);
  EXPECT_EQ(counters.scans_accepted, 40u + 200u - (40u - FW_SCAN_RING));
  Stream stream = split_packets(dev().uart_bytes);
  expect_and_drop_boot_marker(stream);
  // The kept scans are the first 32, in order.
  ASSERT_GE(stream.packets.size(), 9u);
  EXPECT_EQ(scans_of(stream.packets[7])[3], fake_hal::pattern_scan(31));
  EXPECT_EQ(scans_of(stream.packets[8])[0], fake_hal::pattern_scan(40));
  EXPECT_EQ(stream.packets[8].device_time_us, dev().scan_times_ns[40] / 1000u);
  // The status packet after 200 accepted scans reports the loss.
  bool saw_status = false;
  for (const Packet& packet : stream.packets) {
    if (packet.type == kStatus) {
      EXPECT_EQ(u32_le(packet.payload.data() + 8), 40u - FW_SCAN_RING);
      saw_status = true;
    }
  }
  EXPECT_TRUE(saw_status);
}

TEST_F(FwMain, OverrunFlagCountsButKeepsTheScan) {
  dev().events_before_stop = 4;
  dev().on_event = [](fake_hal::Device& d, std::uint32_t event) {
    d.deliver_scan(event == 2 ? HAL_ADC_FLAG_OVERRUN : 0u);
  };
  ASSERT_EQ(fw_main(), FW_OK);
  EXPECT_EQ(read_counters().adc_overruns, 1u);
  EXPECT_EQ(read_counters().scans_accepted, 4u);
}

TEST_F(FwMain, ScanOffThePeriodGridClosesThePacketEarly) {
  // Scans 0..5 on the grid, then three periods with no scan (a stalled trigger), then 4 scans.
  dev().events_before_stop = 10;
  dev().on_event = [](fake_hal::Device& d, std::uint32_t event) {
    if (event == 6) d.now_ns += 3ull * d.scan_period_us * 1000u;
    d.deliver_scan();
  };
  ASSERT_EQ(fw_main(), FW_OK);
  Stream stream = split_packets(dev().uart_bytes);
  expect_and_drop_boot_marker(stream);
  ASSERT_EQ(stream.packets.size(), 3u);
  EXPECT_EQ(stream.packets[0].payload[0], 4u);
  EXPECT_EQ(stream.packets[1].payload[0], 2u);
  EXPECT_EQ(stream.packets[1].payload.size(), FW_SAMPLE_PAYLOAD_BYTES(2u));
  EXPECT_EQ(stream.packets[1].device_time_us, dev().scan_times_ns[4] / 1000u);
  EXPECT_EQ(stream.packets[2].payload[0], 4u);
  EXPECT_EQ(stream.packets[2].device_time_us, dev().scan_times_ns[6] / 1000u);
  EXPECT_EQ(stream.packets[2].sequence, 3u);
}

TEST_F(FwMain, SecondRunStartsFromScratchAndRepeatsTheFirst) {
  dev().events_before_stop = 250;
  ASSERT_EQ(fw_main(), FW_OK);
  const std::vector<std::uint8_t> first_run = dev().uart_bytes;
  fake_hal::reset().events_before_stop = 250;
  ASSERT_EQ(fw_main(), FW_OK);
  EXPECT_EQ(dev().uart_bytes, first_run);
  EXPECT_EQ(read_counters().scans_accepted, 250u);
}

TEST_F(FwMain, SequenceNumberWrapsAfter65535) {
  dev().events_before_stop = 4 * 65540;
  dev().on_event = [](fake_hal::Device& d, std::uint32_t) {
    d.deliver_scan();
    d.uart_bytes.clear();  // keep memory flat: only the last packets matter here
  };
  ASSERT_EQ(fw_main(), FW_OK);
  EXPECT_EQ(read_counters().packets_built, 1u + 65540u + 65540u * 4u / 200u) << "with the boot marker";
}

TEST_F(FwMain, HalErrorsAreReturned) {
  dev().final_status = HAL_ERR_IO;
  dev().events_before_stop = 3;
  EXPECT_EQ(fw_main(), HAL_ERR_IO);

  fake_hal::reset().init_status = HAL_ERR_UNSUPPORTED;
  EXPECT_EQ(fw_main(), HAL_ERR_UNSUPPORTED);
  EXPECT_TRUE(dev().dac_writes.empty());

  fake_hal::reset().dac_status = HAL_ERR_ARG;
  EXPECT_EQ(fw_main(), HAL_ERR_ARG);
  EXPECT_EQ(dev().isr, nullptr) << "no scans without the gyro trims";

  fake_hal::reset().final_status = static_cast<hal_status_t>(2);  // no such status in hal.h
  EXPECT_EQ(fw_main(), FW_ERR_HAL_STATUS);
}

}  // namespace
