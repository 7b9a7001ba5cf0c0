#include "hil/device/radio_modem.hpp"

#include <algorithm>
#include <stdexcept>

#include "hil/transport/serial_timing.hpp"

namespace hil::device {

RadioModem::RadioModem(uint32_t uart_baud, uint32_t air_bit_rate_bps, uint32_t fifo_bytes)
    : uart_baud_(uart_baud), air_bit_rate_bps_(air_bit_rate_bps), fifo_bytes_(fifo_bytes) {
  if (uart_baud_ == 0) throw std::invalid_argument("uart_baud: must be > 0");
  if (air_bit_rate_bps_ == 0) throw std::invalid_argument("radio_bit_rate_bps: must be > 0");
  if (fifo_bytes_ == 0) throw std::invalid_argument("modem_buffer_bytes: must be > 0");
}

uint64_t RadioModem::queued_at(int64_t t_ns) const {
  // Bytes whose air start is still in the future at t_ns.
  const auto first_future = std::upper_bound(departures_ns_.begin() + static_cast<long>(departed_),
                                             departures_ns_.end(), t_ns);
  return static_cast<uint64_t>(departures_ns_.end() - first_future);
}

void RadioModem::on_uart(const hil::v1::UartChunk& chunk,
                         google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out) {
  open_chunk_ = nullptr;  // chunks of a new output field start afresh
  const std::string& data = chunk.data();
  for (size_t i = 0; i < data.size(); ++i) {
    // A byte is in the modem once its stop bit has arrived.
    const int64_t arrival_ns = hil::transport::serial_byte_end_ns(chunk.t_first_byte_ns(), i, uart_baud_);
    ++bytes_in_;
    // Forget departures that are long past, so the bookkeeping stays small.
    while (departed_ < departures_ns_.size() && departures_ns_[departed_] <= arrival_ns) ++departed_;
    if (departed_ > 4096) {
      departures_ns_.erase(departures_ns_.begin(), departures_ns_.begin() + static_cast<long>(departed_));
      departed_ = 0;
    }
    if (departures_ns_.size() - departed_ >= fifo_bytes_) {
      ++overflow_bytes_;
      continue;
    }
    emit(arrival_ns, static_cast<uint8_t>(data[i]), out);
  }
}

void RadioModem::emit(int64_t arrival_ns, uint8_t byte,
                      google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out) {
  const int64_t line_free_ns = run_bytes_ == 0 ? INT64_MIN : hil::transport::serial_byte_end_ns(run_start_ns_, run_bytes_ - 1, air_bit_rate_bps_);
  int64_t start_ns;
  if (arrival_ns >= line_free_ns) {
    // The air is idle: a new run starts with this byte.
    run_start_ns_ = arrival_ns;
    run_bytes_ = 0;
    start_ns = arrival_ns;
    open_chunk_ = nullptr;
  } else {
    start_ns = hil::transport::serial_byte_end_ns(run_start_ns_, run_bytes_ - 1, air_bit_rate_bps_);
  }
  if (open_chunk_ == nullptr) {
    open_chunk_ = out.Add();
    open_chunk_->set_t_first_byte_ns(start_ns);
    open_chunk_->set_byte_period_ns(10'000'000'000ll / air_bit_rate_bps_);
  }
  open_chunk_->mutable_data()->push_back(static_cast<char>(byte));
  departures_ns_.push_back(start_ns);
  ++run_bytes_;
  ++bytes_out_;
}

void RadioModem::on_air(const hil::v1::RadioChunk& chunk,
                        google::protobuf::RepeatedPtrField<hil::v1::UartChunk>& out) {
  if (chunk.byte_period_ns() <= 0) throw std::invalid_argument("RadioChunk.byte_period_ns: must be > 0");
  hil::v1::UartChunk* open = nullptr;
  const std::string& data = chunk.data();
  for (size_t i = 0; i < data.size(); ++i) {
    ++downlink_in_;
    // Whole once its last bit has arrived over the air.
    const int64_t arrival_ns = chunk.t_first_byte_ns() + static_cast<int64_t>(i + 1) * chunk.byte_period_ns();
    const int64_t line_free_ns =
        rx_run_bytes_ == 0 ? INT64_MIN : hil::transport::serial_byte_end_ns(rx_run_start_ns_, rx_run_bytes_ - 1, uart_baud_);
    if (open == nullptr || arrival_ns >= line_free_ns) {
      // The UART towards the MCU is idle: a new back-to-back run starts with this byte.
      rx_run_start_ns_ = std::max(arrival_ns, line_free_ns);
      rx_run_bytes_ = 0;
      open = out.Add();
      open->set_t_first_byte_ns(rx_run_start_ns_);
    }
    open->mutable_data()->push_back(data[i]);
    ++rx_run_bytes_;
    ++downlink_out_;
  }
}

}  // namespace hil::device
