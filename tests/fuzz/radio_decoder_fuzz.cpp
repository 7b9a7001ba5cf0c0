// Fuzz target: the PC side's radio decoder (hil/radio/decoder.hpp) on arbitrary bytes in arbitrary
// chunkings. The first input byte chooses the chunking, the rest is the stream. Besides the sanitizers,
// it checks what the header promises: the same stream in any chunking gives the same packets and
// counters as in one piece; after finish() every byte is either in an accepted packet or skipped;
// payloads fit the format; and the payload parsers take whatever the decoder delivered.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz_support.hpp"
#include "hil/radio/decoder.hpp"

namespace {

using hil::harness::DecodedPacket;
using hil::harness::RadioCounters;
using hil::harness::RadioDecoder;

struct Decoded {
  std::vector<DecodedPacket> packets;
  RadioCounters counters;
};

// Feeds stream in chunks whose lengths come from a small generator seeded by `chunking` (chunking 0:
// one byte at a time), taking packets after every chunk, then finishes.
Decoded decode(std::span<const std::uint8_t> stream, std::uint8_t chunking) {
  RadioDecoder decoder;
  Decoded out;
  std::uint32_t state = 0x9E3779B9u ^ chunking;
  const std::size_t max_chunk = chunking == 0 ? 1 : 1 + (chunking % 97) * 3;
  std::size_t at = 0;
  while (at < stream.size()) {
    state = state * 1664525u + 1013904223u;
    const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + (state >> 8) % max_chunk);
    decoder.feed(stream.subspan(at, n));
    for (auto& p : decoder.take_packets()) out.packets.push_back(std::move(p));
    at += n;
  }
  decoder.finish();
  for (auto& p : decoder.take_packets()) out.packets.push_back(std::move(p));
  out.counters = decoder.counters();
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::uint8_t> stream(data + 1, size - 1);

  RadioDecoder whole_decoder;
  whole_decoder.feed(stream);
  whole_decoder.finish();
  const Decoded whole{whole_decoder.take_packets(), whole_decoder.counters()};
  const Decoded chunked = decode(stream, data[0]);

  HIL_FUZZ_CHECK(chunked.packets == whole.packets, "the chunking changed the packets decoded");
  HIL_FUZZ_CHECK(chunked.counters == whole.counters, "the chunking changed the counters");
  const RadioCounters& c = whole.counters;
  HIL_FUZZ_CHECK(c.bytes_in == stream.size(), "bytes_in is not the number of bytes fed");
  HIL_FUZZ_CHECK(c.packets_ok == whole.packets.size(), "packets_ok is not the number of packets delivered");
  // A decoder that reports everything (hil radio decode) counts exactly as a plain one.
  RadioDecoder reporting(/*report_all=*/true);
  reporting.feed(stream);
  reporting.finish();
  HIL_FUZZ_CHECK(reporting.counters() == c, "reporting everything changed the counters");
  HIL_FUZZ_CHECK(reporting.take_packets().size() == c.packets_ok + c.duplicates + c.crc_rejected,
                 "a reporting decoder lists each delivered, duplicate, old and CRC-rejected packet once");

  std::uint64_t accepted_bytes = 0;
  std::uint64_t previous_end = 0;
  for (const DecodedPacket& p : whole.packets) {
    HIL_FUZZ_CHECK(p.payload.size() <= 255, "a payload longer than the length byte allows");
    const std::uint64_t packet_bytes = hil::harness::kRadioHeaderBytes + p.payload.size() + hil::harness::kRadioCrcBytes;
    HIL_FUZZ_CHECK(p.stream_offset >= previous_end, "packets overlap or are out of stream order");
    HIL_FUZZ_CHECK(p.stream_offset + packet_bytes <= stream.size(), "a packet beyond the end of the stream");
    HIL_FUZZ_CHECK(stream[p.stream_offset] == hil::harness::kRadioSyncByte0 &&
                       stream[p.stream_offset + 1] == hil::harness::kRadioSyncByte1,
                   "a packet that does not start with the sync word");
    previous_end = p.stream_offset + packet_bytes;
    accepted_bytes += packet_bytes;
    (void)hil::harness::parse_samples(p);
    (void)hil::harness::parse_status(p);
    (void)hil::harness::parse_ack(p);
  }
  // Duplicates are accepted but not delivered, so the byte balance is exact only without them.
  if (c.duplicates == 0) {
    HIL_FUZZ_CHECK(accepted_bytes + c.bytes_skipped == c.bytes_in,
                   "bytes of accepted packets plus skipped bytes differ from bytes_in");
  } else {
    HIL_FUZZ_CHECK(accepted_bytes + c.bytes_skipped <= c.bytes_in, "more bytes accounted for than fed");
  }
  return 0;
}
