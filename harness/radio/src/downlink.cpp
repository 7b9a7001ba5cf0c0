#include "hil/radio/downlink.hpp"

#include <algorithm>
#include <cmath>

namespace hil::harness {

std::string ack_status_name(std::uint8_t status) {
  switch (status) {
    case 0: return "ok";
    case 1: return "unknown_command";
    case 2: return "bad_length";
    case 3: return "bad_argument";
    case 4: return "refused";
    case 5: return "nvm_error";
    case 6: return "hal_error";
    default: return "status_" + std::to_string(status);
  }
}

Downlink::Downlink(const std::vector<ScheduledCommand>& commands, const hil::v1::DeviceProfile& profile,
                   RetransmissionPolicy policy)
    : commands_(commands), policy_(policy), byte_period_ns_(10'000'000'000ll / std::max<uint32_t>(1, profile.radio_bit_rate_bps())) {}

void Downlink::put_on_air(int64_t t_ns, const std::vector<std::uint8_t>& bytes,
                          google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out) {
  auto* chunk = out.Add();
  chunk->set_t_first_byte_ns(t_ns);
  chunk->set_byte_period_ns(byte_period_ns_);
  chunk->set_data(std::string(bytes.begin(), bytes.end()));
  air_free_ns_ = t_ns + static_cast<int64_t>(bytes.size()) * byte_period_ns_;
  bytes_sent_ += bytes.size();
}

void Downlink::fill(int64_t t_begin_ns, int64_t t_end_ns,
                    google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& out) {
  // Decided at the quantum's start from the acknowledgements delivered so far, so the decision does not
  // depend on how the nodes' work interleaves inside a quantum (the runs' bit-identity).
  const auto timeout_ns = static_cast<int64_t>(std::llround(policy_.ack_timeout_s * 1e9));
  for (Sent& s : sent_) {
    if (s.acked || s.attempts > policy_.retries || s.last_sent_ns + timeout_ns > t_begin_ns) continue;
    const int64_t t_ns = std::max(t_begin_ns, air_free_ns_);
    ++s.attempts;
    ++retransmissions_;
    s.last_sent_ns = t_ns;
    put_on_air(t_ns, s.bytes, out);
  }
  while (next_ < commands_.size()) {
    const ScheduledCommand& command = commands_[next_];
    const int64_t at_ns = static_cast<int64_t>(std::llround(command.at_s * 1e9));
    if (at_ns >= t_end_ns) break;
    ++next_;
    const int64_t t_ns = std::max({at_ns, t_begin_ns, air_free_ns_});
    if (command.command == "raw") {
      ++raw_sent_;
      put_on_air(t_ns, command.payload, out);  // raw packets are test probes: never retransmitted
      continue;
    }
    Sent s;
    s.command = &command;
    s.sequence = next_sequence_++;
    s.t_ns = s.last_sent_ns = t_ns;
    s.bytes = encode_command(command.type, s.sequence, command.payload);
    by_sequence_[s.sequence] = sent_.size();
    sent_.push_back(std::move(s));
    put_on_air(t_ns, sent_.back().bytes, out);
  }
}

void Downlink::on_ack(const AckPayload& ack, int64_t device_time_us) {
  const auto it = by_sequence_.find(ack.command_sequence);
  if (it == by_sequence_.end()) {
    ++acks_unmatched_;  // e.g. the answer to a raw packet that happened to be CRC-good
    return;
  }
  Sent& s = sent_[it->second];
  if (s.command->type != ack.command_type) {
    ++acks_type_mismatch_;
    return;
  }
  if (s.acked) {
    ++s.duplicate_acks;
    return;
  }
  s.acked = true;
  s.status = ack.status;
  s.ack_device_time_us = device_time_us;
}

void Downlink::report(nlohmann::json& summary) const {
  nlohmann::json list = nlohmann::json::array();
  std::uint64_t acked = 0, ok = 0, rejected = 0, unanswered = 0;
  std::map<std::string, std::uint64_t> by_status;
  for (const Sent& s : sent_) {
    nlohmann::json entry = {{"command", s.command->command},
                            {"sequence", s.sequence},
                            {"t_s", static_cast<double>(s.t_ns) * 1e-9},
                            {"attempts", s.attempts},
                            {"duplicate_acks", s.duplicate_acks},
                            {"scenario_line", s.command->line}};
    if (s.acked) {
      ++acked;
      s.status == 0 ? ++ok : ++rejected;
      ++by_status[ack_status_name(s.status)];
      entry["status"] = ack_status_name(s.status);
      entry["ack_latency_s"] = static_cast<double>(s.ack_device_time_us) * 1e-6 - static_cast<double>(s.t_ns) * 1e-9;
    } else {
      ++unanswered;
      entry["status"] = "unanswered";
    }
    list.push_back(entry);
  }
  summary["commands"] = {{"sent", sent_.size()},
                         {"acknowledged", acked},
                         {"accepted", ok},
                         {"rejected", rejected},
                         {"unanswered", unanswered},
                         {"by_status", by_status},
                         {"raw_packets_sent", raw_sent_},
                         {"retransmissions", retransmissions_},
                         {"ack_timeout_s", policy_.ack_timeout_s},
                         {"retries", policy_.retries},
                         {"acks_unmatched", acks_unmatched_},
                         {"acks_type_mismatch", acks_type_mismatch_},
                         {"downlink_bytes", bytes_sent_},
                         {"not_sent", commands_.size() - next_},
                         // sent = acknowledged + unanswered: every command is accounted for.
                         {"accounted", sent_.size() == acked + unanswered},
                         {"list", list}};
}

}  // namespace hil::harness
