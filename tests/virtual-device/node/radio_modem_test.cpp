// The UART-to-radio modem: timing at the two bit rates, FIFO overflow counted, nothing lost silently.
#include <gtest/gtest.h>

#include "hil/device/radio_modem.hpp"
#include "hil/transport/serial_timing.hpp"

namespace {

using hil::device::RadioModem;
using Chunks = google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>;

hil::v1::UartChunk chunk(int64_t t_ns, size_t bytes, char first = 0) {
  hil::v1::UartChunk c;
  c.set_t_first_byte_ns(t_ns);
  for (size_t i = 0; i < bytes; ++i) c.mutable_data()->push_back(static_cast<char>(first + i));
  return c;
}

TEST(SerialTiming, ExactOverLongRuns) {
  // 57600 baud: 10 bits take 173611.1 ns; a million bytes end at 1e6 * 1e10 / 57600 ns, rounded up.
  EXPECT_EQ(hil::transport::serial_byte_end_ns(0, 0, 57600), 173612);
  EXPECT_EQ(hil::transport::serial_byte_end_ns(0, 999'999, 57600), 173'611'111'112);
  EXPECT_EQ(hil::transport::serial_bytes_done(0, 173'611'111'112, 57600), 1'000'000u);
  EXPECT_EQ(hil::transport::serial_bytes_done(0, 173'611'111'110, 57600), 999'999u);
}

TEST(RadioModem, BytesLeaveAtTheAirRateInOrder) {
  RadioModem modem(57600, 38400, 256);
  Chunks out;
  modem.on_uart(chunk(1'000'000, 10, 'a'), out);
  ASSERT_EQ(out.size(), 1);
  EXPECT_EQ(out[0].data(), "abcdefghij");
  // The first byte is on the air once its UART stop bit has arrived.
  EXPECT_EQ(out[0].t_first_byte_ns(), 1'000'000 + 173612);
  EXPECT_EQ(out[0].byte_period_ns(), 260416);
  EXPECT_EQ(modem.bytes_in(), 10u);
  EXPECT_EQ(modem.bytes_out(), 10u);
  EXPECT_EQ(modem.overflow_bytes(), 0u);
}

TEST(RadioModem, IdleAirStartsANewRun) {
  RadioModem modem(57600, 38400, 256);
  Chunks out;
  modem.on_uart(chunk(0, 2), out);
  modem.on_uart(chunk(100'000'000, 2), out);  // long after the first run ended
  ASSERT_EQ(out.size(), 2);
  EXPECT_EQ(out[1].t_first_byte_ns(), 100'000'000 + 173612);
}

TEST(RadioModem, FullFifoLosesBytesAndCountsThem) {
  // The UART (57600) outruns the air (38400): a long burst overflows a small FIFO.
  RadioModem modem(57600, 38400, 8);
  Chunks out;
  modem.on_uart(chunk(0, 200), out);
  EXPECT_GT(modem.overflow_bytes(), 0u);
  EXPECT_EQ(modem.bytes_in(), 200u);
  EXPECT_EQ(modem.bytes_out() + modem.overflow_bytes(), modem.bytes_in());
  size_t on_air = 0;
  for (const auto& c : out) on_air += c.data().size();
  EXPECT_EQ(on_air, modem.bytes_out());
}

TEST(RadioModem, TrafficWithinTheAirRateIsNeverLost) {
  // 57 bytes every 20 ms (the firmware's sample packets) is 75 % of 38400 bit/s.
  RadioModem modem(57600, 38400, 256);
  Chunks out;
  for (int i = 0; i < 500; ++i) modem.on_uart(chunk(i * 20'000'000LL, 57), out);
  EXPECT_EQ(modem.overflow_bytes(), 0u);
  EXPECT_EQ(modem.bytes_out(), 500u * 57u);
  EXPECT_EQ(modem.queued_at(500 * 20'000'000LL), 0u);
}

TEST(RadioModem, RejectsZeroRates) {
  EXPECT_THROW(RadioModem(0, 38400, 256), std::invalid_argument);
  EXPECT_THROW(RadioModem(57600, 0, 256), std::invalid_argument);
  EXPECT_THROW(RadioModem(57600, 38400, 0), std::invalid_argument);
}

TEST(RadioModem, DownlinkBytesReachTheUartWhenWholeAndNoneIsLost) {
  // 38400 bit/s on air (260416 ns a byte), 57600 baud to the MCU (173611 ns a byte): each byte is passed on
  // as soon as its last bit has arrived, and the faster UART is idle again before the next one arrives.
  RadioModem modem(57600, 38400, 256);
  hil::v1::RadioChunk air;
  air.set_t_first_byte_ns(1'000'000);
  air.set_byte_period_ns(260'416);
  air.set_data(std::string("\x14\x6F\x18\x00", 4));
  google::protobuf::RepeatedPtrField<hil::v1::UartChunk> uart;
  modem.on_air(air, uart);
  ASSERT_EQ(uart.size(), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(uart[i].t_first_byte_ns(), 1'000'000 + (i + 1) * 260'416) << i;
    EXPECT_EQ(uart[i].data(), air.data().substr(static_cast<size_t>(i), 1));
  }
  EXPECT_EQ(modem.downlink_bytes_in(), 4u);
  EXPECT_EQ(modem.downlink_bytes_out(), 4u);
  // A UART slower than the air: bytes queue back to back behind each other in one run.
  RadioModem slow(9600, 38400, 256);
  google::protobuf::RepeatedPtrField<hil::v1::UartChunk> runs;
  slow.on_air(air, runs);
  ASSERT_EQ(runs.size(), 1);
  EXPECT_EQ(runs[0].t_first_byte_ns(), 1'000'000 + 260'416);
  EXPECT_EQ(runs[0].data(), air.data());
  EXPECT_EQ(slow.downlink_bytes_out(), 4u);
}

}  // namespace
