// A reader of pcapng captures (the IETF draft "PCAP Next Generation Dump File Format"), as far as the
// harness's radio.pcapng uses it (docs/radio-debugging.md): one little-endian section, interface
// descriptions, enhanced (and simple and obsolete) packet blocks with their comments. It never trusts the
// file: a truncated or garbled block ends the reading, and what came before it is kept.
#pragma once

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

namespace hil::harness {

inline constexpr std::uint32_t kPcapngSectionHeader = 0x0A0D0D0A;

// True when `in` starts with a pcapng section header block (its type is byte-order independent); leaves
// `in` at its start again, its error state cleared.
bool starts_as_pcapng(std::istream& in);

struct PcapngInterface {
  std::uint16_t link_type = 0;
  std::string name, description;  // if_name, if_description ("" when absent)
  // Timestamp units per second (if_tsresol; 10^6 when absent).
  std::uint64_t units_per_s = 1'000'000;
  bool units_are_power_of_two = false;
  std::uint8_t tsresol_exponent = 6;
};

struct PcapngPacket {
  std::uint32_t interface_id = 0;
  std::int64_t timestamp_ns = 0;      // 0 for a simple packet block (it has none)
  std::vector<std::uint8_t> data;     // the captured bytes
  std::uint32_t original_length = 0;
  std::string comment;                // opt_comment, "" when absent
  std::uint64_t frame = 0;            // 1-based, counting every packet block of the file (Wireshark's)
  std::uint64_t file_offset = 0;      // of the block
};

class PcapngReader {
 public:
  // Reads the section header; throws std::invalid_argument if the stream does not start with one (a
  // section header cut short is damage: next() then returns nothing).
  explicit PcapngReader(std::istream& in);

  // The next packet block, or nullopt at the end of the file or at the first damaged block (then
  // damage() says what and where). Interface descriptions met on the way are added to interfaces().
  std::optional<PcapngPacket> next();

  const std::vector<PcapngInterface>& interfaces() const { return interfaces_; }
  // Empty while the file is whole; otherwise what ended the reading, with its byte offset.
  const std::string& damage() const { return damage_; }

 private:
  bool read_block(std::uint32_t& type, std::vector<std::uint8_t>& body);
  void add_interface(const std::vector<std::uint8_t>& body);

  std::istream& in_;
  std::uint64_t offset_ = 0;       // of the next block
  std::uint64_t block_offset_ = 0; // of the block just read
  std::uint64_t frames_ = 0;
  std::vector<PcapngInterface> interfaces_;
  std::string damage_;
  std::string head_;  // the first bytes of the block just read (up to 8)
};

// Nanoseconds from a timestamp in an interface's units.
std::int64_t pcapng_timestamp_ns(const PcapngInterface& interface, std::uint64_t timestamp);

}  // namespace hil::harness
