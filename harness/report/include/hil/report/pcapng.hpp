// pcapng files (the IETF draft "PCAP Next Generation Dump File Format"): a streaming writer of one
// little-endian section with interfaces and Enhanced Packet Blocks, and a reader of such files. Every
// write is checked; a bad file read is an error naming the file and the byte offset.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::harness {

inline constexpr uint16_t kLinkTypeUser0 = 147;

// A file that is not the pcapng it claims to be (bad input, not a failure of the machine).
class PcapngFormatError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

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

struct PcapngInterface {
  uint16_t link_type = 0;
  std::string name, description;
  int tsresol_exponent = 6;  // time stamps in 10^-exponent s (the default is microseconds)
};

struct PcapngPacket {
  uint32_t interface = 0;
  uint64_t timestamp = 0;   // in the interface's resolution
  std::vector<uint8_t> bytes;
  std::string comment;
  uint64_t file_offset = 0;  // of its block
};

// Reads one little-endian section block by block; other block types are skipped.
class PcapngReader {
 public:
  // Throws std::runtime_error when the file cannot be opened, PcapngFormatError when it does not start
  // with a Section Header Block.
  explicit PcapngReader(const std::filesystem::path& file);

  // The next Enhanced or Simple Packet Block, nullopt at the end of the file; throws PcapngFormatError
  // naming the file and byte offset for a truncated or malformed block.
  std::optional<PcapngPacket> next();
  // The interfaces described so far, by id.
  const std::vector<PcapngInterface>& interfaces() const { return interfaces_; }

 private:
  [[noreturn]] void fail(uint64_t offset, const std::string& what) const;
  bool read_block(uint32_t& type, std::string& body, uint64_t& offset);

  std::filesystem::path file_;
  std::ifstream in_;
  uint64_t offset_ = 0, file_bytes_ = 0;
  std::vector<PcapngInterface> interfaces_;
};

}  // namespace hil::harness
