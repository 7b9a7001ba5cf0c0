// The PC's side of the downlink (docs/radio-protocol.md, "Downlink"): the scenario's commands encoded and
// put on the air at their times and at the radio's bit rate, and the firmware's acknowledgements matched
// to them by command sequence number.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/radio/decoder.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::harness {

// A command the PC sends over the downlink at a virtual time (docs/scenarios.md, "Firmware").
struct ScheduledCommand {
  double at_s = 0;
  std::string command;                // start, stop, set_rate, set_scan_period_us, read_nvm, write_nvm, reset,
                                      // watchdog_test, raw
  std::uint8_t type = 0;              // command type; raw: none (bytes sent as they are)
  std::vector<std::uint8_t> payload;  // raw: the whole packet
  int line = 0;                       // in the scenario file, for reports
};

// When the PC sends a command again (docs/radio-protocol.md, "Retransmission"): a command with no
// acknowledgement ack_timeout_s after it went on the air is sent again, with the same sequence number, at
// the first quantum start at or after that deadline, at most `retries` times.
struct RetransmissionPolicy {
  double ack_timeout_s = 1.0;
  unsigned retries = 3;
};

class Downlink {
 public:
  Downlink(const std::vector<ScheduledCommand>& commands, const hil::v1::DeviceProfile& profile,
           RetransmissionPolicy policy = {});

  // Appends the retransmissions due at t_begin_ns (decided from the acknowledgements received so far),
  // then the commands due in [t_begin_ns, t_end_ns), to a DeviceStep's downlink, back to back on the air
  // (a command that finds the air busy waits for it).
  void fill(int64_t t_begin_ns, int64_t t_end_ns, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out);

  // An acknowledgement from the uplink, stamped with the device time of its packet.
  void on_ack(const AckPayload& ack, int64_t device_time_us);

  // "commands": sent, acknowledged, rejected (by status), unanswered, and one entry per command.
  void report(nlohmann::json& summary) const;

  std::uint64_t bytes_sent() const { return bytes_sent_; }

 private:
  struct Sent {
    const ScheduledCommand* command = nullptr;
    std::uint16_t sequence = 0;
    int64_t t_ns = 0;              // first byte on the air
    int64_t last_sent_ns = 0;      // the latest transmission's first byte
    unsigned attempts = 1;         // transmissions, the first included
    std::vector<std::uint8_t> bytes;
    bool acked = false;
    std::uint8_t status = 0;
    int64_t ack_device_time_us = 0;
    std::uint64_t duplicate_acks = 0;
  };
  void put_on_air(int64_t t_ns, const std::vector<std::uint8_t>& bytes,
                  google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out);
  const std::vector<ScheduledCommand>& commands_;  // in time order
  RetransmissionPolicy policy_;
  int64_t byte_period_ns_;
  std::size_t next_ = 0;           // next command of the scenario to send
  std::uint16_t next_sequence_ = 1;
  int64_t air_free_ns_ = 0;
  std::vector<Sent> sent_;
  std::map<std::uint16_t, std::size_t> by_sequence_;
  std::uint64_t bytes_sent_ = 0, raw_sent_ = 0, retransmissions_ = 0, acks_unmatched_ = 0, acks_type_mismatch_ = 0;
};

// The name of an acknowledgement status (docs/radio-protocol.md).
std::string ack_status_name(std::uint8_t status);

}  // namespace hil::harness
