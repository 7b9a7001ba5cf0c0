// The 433 MHz radio modem: bytes arrive from the MCU's UART (8N1 at uart_baud), wait in a FIFO and leave
// over the air at radio_bit_rate_bps (10 bits per byte on air, as transparent modems frame them).
// A byte that finds the FIFO full is lost and counted: sent = on air + counted lost (+ still queued).
#pragma once

#include <cstdint>
#include <vector>

#include "hil/v1/frames.pb.h"

namespace hil::device {

class RadioModem {
 public:
  RadioModem(uint32_t uart_baud, uint32_t air_bit_rate_bps, uint32_t fifo_bytes);

  // Takes one UART chunk; air bytes it produces are appended to `out` as contiguous runs.
  void on_uart(const hil::v1::UartChunk& chunk, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out);

  // The downlink: bytes received over the air (from the PC) go to the MCU's UART receiver, back to back
  // at the UART's baud rate, each as soon as it has arrived whole (transparent modem, no buffering limit:
  // the UART is faster than the air, so nothing accumulates).
  void on_air(const hil::v1::RadioChunk& chunk, google::protobuf::RepeatedPtrField<hil::v1::UartChunk>& out);
  uint64_t downlink_bytes_in() const { return downlink_in_; }
  uint64_t downlink_bytes_out() const { return downlink_out_; }

  uint64_t bytes_in() const { return bytes_in_; }
  uint64_t bytes_out() const { return bytes_out_; }
  uint64_t overflow_bytes() const { return overflow_bytes_; }
  // Bytes waiting in the FIFO at virtual time t_ns.
  uint64_t queued_at(int64_t t_ns) const;

 private:
  void emit(int64_t arrival_ns, uint8_t byte, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out);

  uint32_t uart_baud_, air_bit_rate_bps_, fifo_bytes_;
  // The current air run: bytes go out back to back from run_start_ns_.
  int64_t run_start_ns_ = 0;
  uint64_t run_bytes_ = 0;
  hil::v1::RadioChunk* open_chunk_ = nullptr;
  // Start times on air of the bytes still queued or on air, to know the FIFO level at an arrival.
  std::vector<int64_t> departures_ns_;
  size_t departed_ = 0;
  uint64_t bytes_in_ = 0, bytes_out_ = 0, overflow_bytes_ = 0;
  // Downlink UART run towards the MCU.
  int64_t rx_run_start_ns_ = 0;
  uint64_t rx_run_bytes_ = 0;
  uint64_t downlink_in_ = 0, downlink_out_ = 0;
};

}  // namespace hil::device
