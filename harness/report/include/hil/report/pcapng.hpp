// pcapng files (the IETF draft "PCAP Next Generation Dump File Format"): a streaming writer of one
// little-endian section with interfaces and Enhanced Packet Blocks. Every write is checked. (The reader
// is hil/radio/pcapng_reader.hpp.)
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::harness {

inline constexpr uint16_t kLinkTypeUser0 = 147;


class PcapngWriter {
 public:
  PcapngWriter() = default;  // writes nothing
  // Creates `file` and writes the Section Header Block with shb_userappl = application.
  PcapngWriter(const std::filesystem::path& file, const std::string& application);
  PcapngWriter(PcapngWriter&&) = default;
  PcapngWriter& operator=(PcapngWriter&&) = default;

  bool is_open() const { return out_.is_open(); }
  // Adds an Interface Description Block (nanosecond time stamps); returns its interface id.
  uint32_t add_interface(uint16_t link_type, const std::string& name, const std::string& description);
  // One Enhanced Packet Block; comment empty: no opt_comment.
  void write_packet(uint32_t interface, uint64_t t_ns, std::span<const uint8_t> bytes, const std::string& comment);
  // Flushes and closes; throws std::runtime_error naming the file when any write or the close failed.
  void close();

 private:
  void write_block(uint32_t type, const std::string& body);

  std::filesystem::path file_;
  std::ofstream out_;
  uint32_t interfaces_ = 0;
};

}  // namespace hil::harness
