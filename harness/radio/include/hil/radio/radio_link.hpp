// Both directions of the radio between the device's modem and the PC: the channels, the capture
// (radio.pcapng, docs/radio-channel.md) and the exact accounting of the receiver against the channel's truth.
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "hil/radio/decoder.hpp"
#include "hil/radio/radio_channel.hpp"
#include "hil/report/pcapng.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::harness {

// The capture's four interfaces, in this order (their ids).
enum class CaptureInterface : uint32_t { uplink_sent = 0, uplink_received = 1, downlink_sent = 2, downlink_received = 3 };

class RadioLink {
 public:
  // capture empty: no radio.pcapng. air_byte_period_ns: one byte on the air at the profile's bit rate.
  RadioLink(const RadioChannelConfig& config, uint64_t seed, int64_t air_byte_period_ns,
            const std::filesystem::path& capture);

  // The PC's command bytes of a quantum ending at t_end_ns: what reaches the device's modem before then.
  void downlink(const google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& sent, int64_t t_end_ns,
                google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& to_device);
  // The device's air bytes of a quantum ending at t_end_ns: what reaches the PC before then.
  void uplink(const google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& air, int64_t t_end_ns,
              google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& to_pc);
  // End of the run at t_ns: the uplink's last bytes go to the PC, the downlink's are counted in flight;
  // the capture is closed (checked).
  void finish(int64_t t_ns, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& to_pc);

  // The radio faults of the run (kinds KIND_RADIO_*; target "uplink" or "downlink"), before the first
  // byte; throws std::invalid_argument for another kind or target.
  void add_faults(const std::vector<hil::v1::Fault>& faults);
  // The faults' confirmations due by t_ns (both directions), in time order.
  void take_fault_reports(int64_t t_ns, std::vector<hil::v1::FaultApplied>& out);

  // Whether the receiver accepted exactly the packets the channel delivered intact (after finish()).
  bool receiver_agrees(const RadioCounters& receiver) const;
  // "radio_channel": each direction's impairments and truth, and the accounting of both views.
  void report(const RadioCounters& receiver, nlohmann::json& summary) const;

 private:
  void on_block(CaptureInterface sent, CaptureInterface received, const CaptureBlock& block);
  void on_intact(uint64_t offset, uint64_t bytes);
  void audit_received(const google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& to_pc);
  void match();

  RadioChannel uplink_, downlink_;
  PcapngWriter capture_;
  // The receiver's view, decoded again from the same bytes, against the channel's intact packets.
  RadioDecoder audit_;
  std::deque<std::pair<uint64_t, uint64_t>> accepted_, intact_;  // (received offset, bytes)
  uint64_t matched_ = 0, accepted_not_intact_ = 0, intact_not_accepted_ = 0;
  std::vector<nlohmann::json> disagreements_;  // the first few, for the report
  int64_t downlink_end_ns_ = 0;
};

}  // namespace hil::harness
