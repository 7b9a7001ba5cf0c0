// The firmware's uplink bytes read with the harness's decoder (written from the protocol page, not from
// the firmware), sorted for the tests' checks.
#pragma once

#include <cstdint>
#include <vector>

#include "hil/radio/decoder.hpp"

namespace hil::test {

struct DecodedUplink {
  std::vector<hil::harness::DecodedPacket> packets;
  hil::harness::RadioCounters counters;
  std::vector<hil::harness::StatusPayload> statuses;      // the periodic ones
  std::vector<hil::harness::StatusPayload> boot_markers;  // the first packet of each boot
  std::vector<std::uint16_t> boot_sequences;              // the sequence number of each boot marker
  std::vector<hil::harness::AckPayload> acks;
};

inline DecodedUplink decode_uplink(const std::vector<std::uint8_t>& bytes) {
  hil::harness::RadioDecoder decoder;
  decoder.feed(bytes);
  decoder.finish();
  DecodedUplink d;
  d.packets = decoder.take_packets();
  d.counters = decoder.counters();
  for (const auto& p : d.packets) {
    if (auto s = hil::harness::parse_status(p)) {
      if ((s->state & hil::harness::kRadioStatusStateBoot) != 0) {
        d.boot_markers.push_back(*s);
        d.boot_sequences.push_back(p.sequence);
      } else {
        d.statuses.push_back(*s);
      }
    }
    if (auto a = hil::harness::parse_ack(p)) d.acks.push_back(*a);
  }
  return d;
}

}  // namespace hil::test
