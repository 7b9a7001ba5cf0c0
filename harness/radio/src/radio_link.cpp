#include "hil/radio/radio_link.hpp"

#include <algorithm>
#include <stdexcept>

namespace hil::harness {
namespace {

constexpr size_t kDisagreementsListed = 20;

nlohmann::json impairments_json(const LinkImpairments& l) {
  nlohmann::json fades = nlohmann::json::array();
  for (const auto& f : l.fades) fades.push_back({{"start_s", static_cast<double>(f.start_ns) * 1e-9}, {"end_s", static_cast<double>(f.end_ns) * 1e-9}});
  const auto& ge = l.gilbert_elliott;
  return {{"bit_error_rate", l.bit_error_rate},
          {"gilbert_elliott",
           ge.enabled ? nlohmann::json{{"p_good_to_bad", ge.p_good_to_bad}, {"p_bad_to_good", ge.p_bad_to_good},
                                       {"ber_good", ge.ber_good}, {"ber_bad", ge.ber_bad}}
                      : nlohmann::json(nullptr)},
          {"fades", fades},
          {"false_bytes_per_s", l.false_bytes_per_s},
          {"latency_ms", static_cast<double>(l.latency_ns) * 1e-6},
          {"jitter_ms", static_cast<double>(l.jitter_ns) * 1e-6}};
}

nlohmann::json truth_json(const ChannelTruth& t) {
  return {{"bytes_sent", t.bytes_sent},
          {"bits_sent", t.bits_sent},
          {"bytes_delivered", t.bytes_delivered},
          {"bytes_dropped", t.bytes_dropped},
          {"bytes_dropped_by_fade", t.bytes_dropped_by_fade},
          {"bytes_in_flight", t.bytes_in_flight},
          {"bytes_corrupted", t.bytes_corrupted},
          {"bits_flipped", t.bits_flipped},
          {"false_bytes", t.false_bytes},
          {"received_stream_bytes", t.received_stream_bytes},
          {"packets_sent", t.packets_sent},
          {"packets_intact", t.packets_intact},
          {"packets_corrupt", t.packets_corrupt},
          {"packets_lost_whole", t.packets_lost_whole},
          {"packets_in_flight", t.packets_in_flight},
          {"bytes_of_no_packet", t.other_bytes},
          {"gilbert_elliott_bits_bad", t.ge_bits_bad},
          {"gilbert_elliott_bursts", t.ge_bursts},
          // sent = intact + corrupt + lost whole (+ in flight at the end), bytes likewise.
          {"balanced", t.packets_sent == t.packets_intact + t.packets_corrupt + t.packets_lost_whole + t.packets_in_flight &&
                           t.bytes_sent == t.bytes_delivered + t.bytes_dropped + t.bytes_in_flight}};
}

const char* interface_name(CaptureInterface i) {
  switch (i) {
    case CaptureInterface::uplink_sent: return "uplink-sent";
    case CaptureInterface::uplink_received: return "uplink-received";
    case CaptureInterface::downlink_sent: return "downlink-sent";
    case CaptureInterface::downlink_received: return "downlink-received";
  }
  return "";
}

const char* interface_description(CaptureInterface i) {
  switch (i) {
    case CaptureInterface::uplink_sent: return "the bytes the device's modem put on the air";
    case CaptureInterface::uplink_received: return "the bytes the PC's receiver got from the channel";
    case CaptureInterface::downlink_sent: return "the command bytes the PC put on the air";
    case CaptureInterface::downlink_received: return "the bytes the device's modem got from the channel";
  }
  return "";
}

nlohmann::json fault_truth_json(const std::vector<ChannelFault>& faults, const std::vector<ChannelFaultTruth>& truth) {
  nlohmann::json out = nlohmann::json::array();
  auto seconds = [](int64_t ns) { return ns < 0 ? nlohmann::json(nullptr) : nlohmann::json(static_cast<double>(ns) / 1e9); };
  for (size_t k = 0; k < faults.size(); ++k) {
    const auto& t = truth[k];
    out.push_back({{"id", t.id},
                   {"kind", faults[k].kind == ChannelFault::Kind::bit_errors     ? "radio_bit_errors"
                            : faults[k].kind == ChannelFault::Kind::burst_errors ? "radio_burst_errors"
                                                                                 : "radio_fade"},
                   {"bits_in_window", t.bits_in_window},
                   {"bits_flipped", t.bits_flipped},
                   {"bytes_dropped", t.bytes_dropped},
                   {"first_effect_s", seconds(t.first_effect_ns)},
                   {"last_effect_s", seconds(t.last_effect_ns)}});
  }
  return out;
}

}  // namespace

void RadioLink::add_faults(const std::vector<hil::v1::Fault>& faults) {
  std::vector<ChannelFault> up, down;
  for (const auto& f : faults) {
    ChannelFault c;
    c.id = f.id();
    c.start_ns = f.start_ns();
    c.duration_ns = f.duration_ns();
    c.period_ns = f.period_ns();
    c.duty = f.period_ns() > 0 ? f.duty() : 1.0;
    c.draw_seed = f.draw_seed();
    switch (f.kind()) {
      case hil::v1::Fault::KIND_RADIO_BIT_ERRORS:
        c.kind = ChannelFault::Kind::bit_errors;
        c.bit_error_rate = f.value();
        break;
      case hil::v1::Fault::KIND_RADIO_BURST_ERRORS:
        if (f.parameters_size() != 3) throw std::invalid_argument("fault " + std::to_string(f.id()) + ": needs 3 parameters");
        c.kind = ChannelFault::Kind::burst_errors;
        c.burst.enabled = true;
        c.burst.p_good_to_bad = f.parameters(0);
        c.burst.p_bad_to_good = f.parameters(1);
        c.burst.ber_bad = f.parameters(2);
        break;
      case hil::v1::Fault::KIND_RADIO_FADE: c.kind = ChannelFault::Kind::fade; break;
      default: throw std::invalid_argument("fault " + std::to_string(f.id()) + ": not a radio fault");
    }
    if (f.target() == "uplink") {
      up.push_back(c);
    } else if (f.target() == "downlink") {
      down.push_back(c);
    } else {
      throw std::invalid_argument("fault " + std::to_string(f.id()) + ": target must be uplink or downlink, got '" + f.target() + "'");
    }
  }
  uplink_.add_faults(up);
  downlink_.add_faults(down);
}

void RadioLink::take_fault_reports(int64_t t_ns, std::vector<hil::v1::FaultApplied>& out) {
  const size_t first = out.size();
  uplink_.take_fault_reports(t_ns, out);
  downlink_.take_fault_reports(t_ns, out);
  std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                   [](const auto& a, const auto& b) { return a.t_ns() < b.t_ns(); });
}

RadioLink::RadioLink(const RadioChannelConfig& config, uint64_t seed, int64_t air_byte_period_ns,
                     const std::filesystem::path& capture)
    : uplink_(LinkDirection::uplink, config.uplink, seed, air_byte_period_ns),
      downlink_(LinkDirection::downlink, config.downlink, seed, air_byte_period_ns) {
  if (!capture.empty()) {
    capture_ = PcapngWriter(capture, "hil");
    for (auto i : {CaptureInterface::uplink_sent, CaptureInterface::uplink_received, CaptureInterface::downlink_sent,
                   CaptureInterface::downlink_received}) {
      capture_.add_interface(kLinkTypeUser0, interface_name(i), interface_description(i));
    }
  }
  uplink_.set_sinks(
      [this](const CaptureBlock& b) { on_block(CaptureInterface::uplink_sent, CaptureInterface::uplink_received, b); },
      [this](uint64_t offset, uint64_t bytes) { on_intact(offset, bytes); });
  downlink_.set_sinks(
      [this](const CaptureBlock& b) { on_block(CaptureInterface::downlink_sent, CaptureInterface::downlink_received, b); },
      nullptr);
}

void RadioLink::on_block(CaptureInterface sent, CaptureInterface received, const CaptureBlock& block) {
  if (!capture_.is_open()) return;
  const auto interface = static_cast<uint32_t>(block.received ? received : sent);
  capture_.write_packet(interface, static_cast<uint64_t>(std::max<int64_t>(0, block.t_ns)), block.bytes, block.comment);
}

void RadioLink::on_intact(uint64_t offset, uint64_t bytes) {
  intact_.emplace_back(offset, bytes);
  match();
}

void RadioLink::downlink(const google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& sent, int64_t t_end_ns,
                         google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& to_device) {
  for (const auto& chunk : sent) downlink_.send(chunk);
  downlink_.advance(t_end_ns, to_device);
  downlink_end_ns_ = t_end_ns;
}

void RadioLink::uplink(const google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& air, int64_t t_end_ns,
                       google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& to_pc) {
  for (const auto& chunk : air) uplink_.send(chunk);
  const int first = to_pc.size();
  uplink_.advance(t_end_ns, to_pc);
  for (int i = first; i < to_pc.size(); ++i) {
    const auto& data = to_pc.Get(i).data();
    audit_.feed(std::span(reinterpret_cast<const uint8_t*>(data.data()), data.size()));
  }
  for (const auto& p : audit_.take_packets()) accepted_.emplace_back(p.stream_offset, kRadioHeaderBytes + p.payload.size() + kRadioCrcBytes);
  match();
}

void RadioLink::finish(int64_t t_ns, google::protobuf::RepeatedPtrField<hil::v1::RadioChunk>& to_pc) {
  google::protobuf::RepeatedPtrField<hil::v1::RadioChunk> none;
  google::protobuf::RepeatedPtrField<hil::v1::RadioChunk> never_delivered;
  downlink_.finish(std::max(t_ns, downlink_end_ns_), false, never_delivered);
  const int first = to_pc.size();
  uplink_.finish(t_ns, true, to_pc);
  for (int i = first; i < to_pc.size(); ++i) {
    const auto& data = to_pc.Get(i).data();
    audit_.feed(std::span(reinterpret_cast<const uint8_t*>(data.data()), data.size()));
  }
  audit_.finish();
  for (const auto& p : audit_.take_packets()) accepted_.emplace_back(p.stream_offset, kRadioHeaderBytes + p.payload.size() + kRadioCrcBytes);
  match();
  // What is left has no counterpart.
  auto note = [&](const char* what, const std::pair<uint64_t, uint64_t>& p) {
    if (disagreements_.size() < kDisagreementsListed) {
      disagreements_.push_back({{"what", what}, {"received_offset", p.first}, {"bytes", p.second}});
    }
  };
  for (const auto& p : accepted_) {
    ++accepted_not_intact_;
    note("accepted, but not delivered intact by the channel", p);
  }
  for (const auto& p : intact_) {
    ++intact_not_accepted_;
    note("delivered intact by the channel, not accepted by the receiver", p);
  }
  accepted_.clear();
  intact_.clear();
  capture_.close();
}

// Both queues are in stream order, and each side has decided everything before its last entry: a front
// older than the other side's front can no longer find its counterpart.
void RadioLink::match() {
  while (!accepted_.empty() && !intact_.empty()) {
    const auto a = accepted_.front(), t = intact_.front();
    if (a == t) {
      ++matched_;
      accepted_.pop_front();
      intact_.pop_front();
    } else if (a.first < t.first) {
      ++accepted_not_intact_;
      if (disagreements_.size() < kDisagreementsListed) {
        disagreements_.push_back({{"what", "accepted, but not delivered intact by the channel"},
                                  {"received_offset", a.first}, {"bytes", a.second}});
      }
      accepted_.pop_front();
    } else {
      ++intact_not_accepted_;
      if (disagreements_.size() < kDisagreementsListed) {
        disagreements_.push_back({{"what", "delivered intact by the channel, not accepted by the receiver"},
                                  {"received_offset", t.first}, {"bytes", t.second}});
      }
      intact_.pop_front();
    }
  }
}

bool RadioLink::receiver_agrees(const RadioCounters& receiver) const {
  // The audit decoded the bytes the receiver got: its counters must be the receiver's, and its packets the
  // channel's intact ones (a duplicate is accepted but not delivered, so it shows as intact, not accepted).
  // (The counters the bytes decide; reboots and packets missing at the end depend on the receiver's options.)
  const RadioCounters& a = audit_.counters();
  const bool same_bytes = a.bytes_in == receiver.bytes_in && a.packets_ok == receiver.packets_ok &&
                          a.crc_rejected == receiver.crc_rejected && a.header_rejected == receiver.header_rejected &&
                          a.duplicates == receiver.duplicates && a.bytes_skipped == receiver.bytes_skipped;
  return same_bytes && accepted_not_intact_ == 0 && intact_not_accepted_ == receiver.duplicates &&
         uplink_.truth().packets_intact == receiver.packets_ok + receiver.duplicates;
}

void RadioLink::report(const RadioCounters& receiver, nlohmann::json& summary) const {
  const ChannelTruth& up = uplink_.truth();
  nlohmann::json channel;
  channel["random_streams"] = "xoshiro256** per stream from (seed, stream); uplink 0x52414455504C0000 + k, downlink "
                              "0x524144444E4C0000 + k; k = 0 bit errors, 1 Gilbert-Elliott, 2 false bytes, 3 jitter";
  channel["uplink"] = {{"impairments", impairments_json(uplink_.impairments())}, {"truth", truth_json(up)}};
  channel["downlink"] = {{"impairments", impairments_json(downlink_.impairments())},
                         {"truth", truth_json(downlink_.truth())}};
  // Only with faults: a fault-free run's summary stays as it was.
  if (!uplink_.faults().empty()) channel["uplink"]["faults"] = fault_truth_json(uplink_.faults(), uplink_.fault_truth());
  if (!downlink_.faults().empty()) channel["downlink"]["faults"] = fault_truth_json(downlink_.faults(), downlink_.fault_truth());
  const bool agrees = receiver_agrees(receiver);
  channel["accounting"] = {
      {"packets_sent", up.packets_sent},
      {"channel_truth",
       {{"received_intact", up.packets_intact}, {"received_corrupt", up.packets_corrupt}, {"lost_whole", up.packets_lost_whole}}},
      {"receiver",
       {{"received_intact", receiver.packets_ok + receiver.duplicates},
        {"crc_rejected", receiver.crc_rejected},
        {"header_rejected", receiver.header_rejected},
        {"bytes_received", receiver.bytes_in}}},
      {"packets_matched", matched_},
      {"accepted_not_intact", accepted_not_intact_},
      {"intact_not_accepted", intact_not_accepted_},
      {"disagreements", disagreements_},
      {"receiver_agrees", agrees}};
  summary["radio_channel"] = channel;
}

}  // namespace hil::harness
