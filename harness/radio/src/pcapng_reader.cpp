#include "hil/radio/pcapng_reader.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace hil::harness {

bool starts_as_pcapng(std::istream& in) {
  char head[4] = {};
  in.read(head, 4);
  const bool pcapng = in.gcount() == 4 && std::string(head, 4) == std::string("\x0A\x0D\x0D\x0A", 4);
  in.clear();
  in.seekg(0);
  return pcapng;
}
namespace {

constexpr std::uint32_t kInterfaceDescription = 0x00000001;
constexpr std::uint32_t kObsoletePacket = 0x00000002;
constexpr std::uint32_t kSimplePacket = 0x00000003;
constexpr std::uint32_t kEnhancedPacket = 0x00000006;
constexpr std::uint32_t kByteOrderMagic = 0x1A2B3C4D;
// A bound on one block, far above what a radio packet needs, so that a garbled length cannot make the
// reader allocate the machine's memory.
constexpr std::uint32_t kMaxBlockBytes = 16u << 20;

std::uint16_t u16(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
std::uint32_t u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
std::size_t padded(std::size_t n) { return (n + 3) & ~std::size_t{3}; }
std::string hex32(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", v);
  return text;
}

// Calls on_option(code, value) for each option from `at` to the end of the body or opt_endofopt; a
// truncated option ends the list.
template <typename F>
void for_each_option(const std::vector<std::uint8_t>& body, std::size_t at, F on_option) {
  while (at + 4 <= body.size()) {
    const std::uint16_t code = u16(body, at), length = u16(body, at + 2);
    if (code == 0 || at + 4 + length > body.size()) return;
    on_option(code, std::string(body.begin() + static_cast<std::ptrdiff_t>(at + 4),
                                body.begin() + static_cast<std::ptrdiff_t>(at + 4 + length)));
    at += 4 + padded(length);
  }
}

}  // namespace

std::int64_t pcapng_timestamp_ns(const PcapngInterface& interface, std::uint64_t timestamp) {
  const std::uint64_t per_s = interface.units_per_s;
  if (per_s == 1'000'000'000) return static_cast<std::int64_t>(timestamp);
  const std::uint64_t seconds = timestamp / per_s, rest = timestamp % per_s;
  return static_cast<std::int64_t>(seconds * 1'000'000'000 +
                                   static_cast<std::uint64_t>(static_cast<long double>(rest) * 1e9L / per_s));
}

PcapngReader::PcapngReader(std::istream& in) : in_(in) {
  std::uint32_t type = 0;
  std::vector<std::uint8_t> body;
  const bool whole = read_block(type, body);
  // The block type's bytes as far as they were read: a file that does not start with them is no capture.
  const std::string magic("\x0A\x0D\x0D\x0A", 4);
  if (head_.compare(0, std::min<std::size_t>(head_.size(), 4), magic, 0, std::min<std::size_t>(head_.size(), 4)) != 0) {
    throw std::invalid_argument("not a pcapng capture: no section header block at offset 0");
  }
  if (!whole) {
    // A cut section header: a capture, damaged before its first packet. Nothing to read.
    if (damage_.empty()) damage_ = "an empty file";
    return;
  }
  if (type != kPcapngSectionHeader) {
    throw std::invalid_argument("not a pcapng capture: no section header block at offset 0");
  }
  if (body.size() < 16 || u32(body, 0) != kByteOrderMagic) {
    throw std::invalid_argument(body.size() >= 4 && u32(body, 0) == 0x4D3C2B1A ? "a big-endian pcapng section: not supported"
                                                           : "pcapng section header without the byte-order magic");
  }
  if (u16(body, 4) != 1) {
    throw std::invalid_argument("pcapng major version " + std::to_string(u16(body, 4)) + ", expected 1");
  }
}

// One block: type, total length, body, total length again. false at the end of the file or at damage.
bool PcapngReader::read_block(std::uint32_t& type, std::vector<std::uint8_t>& body) {
  block_offset_ = offset_;
  std::uint8_t head[8];
  in_.read(reinterpret_cast<char*>(head), sizeof head);
  const auto got = static_cast<std::size_t>(in_.gcount());
  head_.assign(reinterpret_cast<const char*>(head), got);
  if (got == 0) return false;
  const std::string at = " at offset " + std::to_string(block_offset_);
  if (got < sizeof head) {
    damage_ = "truncated block header" + at;
    return false;
  }
  const std::vector<std::uint8_t> h(head, head + 8);
  type = u32(h, 0);
  const std::uint32_t total = u32(h, 4);
  if (total < 12 || total % 4 != 0 || total > kMaxBlockBytes) {
    damage_ = "block of type " + hex32(type) + " with an impossible length " + std::to_string(total) + at;
    return false;
  }
  body.resize(total - 12);
  in_.read(reinterpret_cast<char*>(body.data()), static_cast<std::streamsize>(body.size()));
  std::uint8_t tail[4];
  if (static_cast<std::size_t>(in_.gcount()) == body.size()) in_.read(reinterpret_cast<char*>(tail), 4);
  if (!in_ || static_cast<std::size_t>(in_.gcount()) != 4 || u32(std::vector<std::uint8_t>(tail, tail + 4), 0) != total) {
    damage_ = (in_ ? "block whose trailing length disagrees with its leading one" : "truncated block") + at +
              " (" + std::to_string(total) + " bytes claimed)";
    return false;
  }
  offset_ += total;
  return true;
}

void PcapngReader::add_interface(const std::vector<std::uint8_t>& body) {
  PcapngInterface interface;
  if (body.size() < 8) {
    damage_ = "interface description too short at offset " + std::to_string(block_offset_);
    return;
  }
  interface.link_type = u16(body, 0);
  for_each_option(body, 8, [&](std::uint16_t code, const std::string& value) {
    if (code == 2) interface.name = value;
    if (code == 3) interface.description = value;
    if (code == 9 && value.size() == 1) {
      const auto v = static_cast<std::uint8_t>(value[0]);
      interface.units_are_power_of_two = (v & 0x80) != 0;
      interface.tsresol_exponent = v & 0x7F;
      std::uint64_t units = 1;
      for (unsigned i = 0; i < interface.tsresol_exponent && units < (1ull << 60); ++i) {
        units *= interface.units_are_power_of_two ? 2 : 10;
      }
      interface.units_per_s = units;
    }
  });
  interfaces_.push_back(interface);
}

std::optional<PcapngPacket> PcapngReader::next() {
  std::uint32_t type = 0;
  std::vector<std::uint8_t> body;
  while (damage_.empty() && read_block(type, body)) {
    const std::string at = " at offset " + std::to_string(block_offset_);
    if (type == kPcapngSectionHeader) {
      interfaces_.clear();  // interface ids are per section
      continue;
    }
    if (type == kInterfaceDescription) {
      add_interface(body);
      continue;
    }
    if (type != kEnhancedPacket && type != kSimplePacket && type != kObsoletePacket) continue;
    PcapngPacket packet;
    packet.frame = ++frames_;
    packet.file_offset = block_offset_;
    std::size_t data_at = 0, captured = 0;
    std::uint64_t timestamp = 0;
    if (type == kSimplePacket) {
      if (body.size() < 4) {
        damage_ = "simple packet block too short" + at;
        return std::nullopt;
      }
      packet.original_length = u32(body, 0);
      data_at = 4;
      captured = std::min<std::size_t>(packet.original_length, body.size() - 4);
    } else {
      if (body.size() < 20) {
        damage_ = "packet block too short" + at;
        return std::nullopt;
      }
      packet.interface_id = type == kEnhancedPacket ? u32(body, 0) : u16(body, 0);
      timestamp = (static_cast<std::uint64_t>(u32(body, 4)) << 32) | u32(body, 8);
      captured = u32(body, 12);
      packet.original_length = u32(body, 16);
      data_at = 20;
      if (captured > body.size() - 20) {
        damage_ = "packet block whose captured length " + std::to_string(captured) + " runs past its block" + at;
        return std::nullopt;
      }
      for_each_option(body, 20 + padded(captured), [&](std::uint16_t code, const std::string& value) {
        if (code == 1) packet.comment = value;
      });
    }
    if (packet.interface_id >= interfaces_.size()) {
      damage_ = "packet block of interface " + std::to_string(packet.interface_id) + ", which was never described" + at;
      return std::nullopt;
    }
    packet.timestamp_ns = pcapng_timestamp_ns(interfaces_[packet.interface_id], timestamp);
    packet.data.assign(body.begin() + static_cast<std::ptrdiff_t>(data_at),
                       body.begin() + static_cast<std::ptrdiff_t>(data_at + captured));
    return packet;
  }
  return std::nullopt;
}

}  // namespace hil::harness
