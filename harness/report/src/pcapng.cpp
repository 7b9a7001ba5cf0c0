#include "hil/report/pcapng.hpp"

#include <stdexcept>

namespace hil::harness {
namespace {

constexpr uint32_t kSectionHeader = 0x0A0D0D0A, kInterfaceDescription = 1, kEnhancedPacket = 6,
                   kByteOrderMagic = 0x1A2B3C4D;
constexpr uint16_t kOptEnd = 0, kOptComment = 1, kIfName = 2, kIfDescription = 3, kIfTsresol = 9,
                   kShbUserAppl = 4;

void put16(std::string& s, uint16_t v) {
  s.push_back(static_cast<char>(v & 0xFF));
  s.push_back(static_cast<char>(v >> 8));
}
void put32(std::string& s, uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void pad4(std::string& s) {
  while (s.size() % 4) s.push_back('\0');
}
void put_option(std::string& s, uint16_t code, const std::string& value) {
  if (value.size() > 0xFFFF) throw std::invalid_argument("pcapng option longer than 65535 bytes");
  put16(s, code);
  put16(s, static_cast<uint16_t>(value.size()));
  s += value;
  pad4(s);
}
void end_options(std::string& s) {
  put16(s, kOptEnd);
  put16(s, 0);
}

}  // namespace

PcapngWriter::PcapngWriter(const std::filesystem::path& file, const std::string& application) : file_(file) {
  out_.open(file, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write " + file.string());
  std::string body;
  put32(body, kByteOrderMagic);
  put16(body, 1);  // major
  put16(body, 0);  // minor
  put32(body, 0xFFFFFFFFu);  // section length -1: not given
  put32(body, 0xFFFFFFFFu);
  put_option(body, kShbUserAppl, application);
  end_options(body);
  write_block(kSectionHeader, body);
}

uint32_t PcapngWriter::add_interface(uint16_t link_type, const std::string& name, const std::string& description) {
  std::string body;
  put16(body, link_type);
  put16(body, 0);  // reserved
  put32(body, 0);  // snap length 0: no limit
  put_option(body, kIfName, name);
  put_option(body, kIfDescription, description);
  put_option(body, kIfTsresol, std::string(1, '\x09'));  // 10^-9 s
  end_options(body);
  write_block(kInterfaceDescription, body);
  return interfaces_++;
}

void PcapngWriter::write_packet(uint32_t interface, uint64_t t_ns, std::span<const uint8_t> bytes,
                                const std::string& comment) {
  if (interface >= interfaces_) throw std::invalid_argument("pcapng: no interface " + std::to_string(interface));
  std::string body;
  put32(body, interface);
  put32(body, static_cast<uint32_t>(t_ns >> 32));
  put32(body, static_cast<uint32_t>(t_ns & 0xFFFFFFFFu));
  put32(body, static_cast<uint32_t>(bytes.size()));  // captured
  put32(body, static_cast<uint32_t>(bytes.size()));  // original
  body.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  pad4(body);
  if (!comment.empty()) {
    put_option(body, kOptComment, comment);
    end_options(body);
  }
  write_block(kEnhancedPacket, body);
}

void PcapngWriter::write_block(uint32_t type, const std::string& body) {
  if (!out_.is_open()) return;
  const uint32_t total = static_cast<uint32_t>(body.size() + 12);
  std::string block;
  put32(block, type);
  put32(block, total);
  block += body;
  put32(block, total);
  out_.write(block.data(), static_cast<std::streamsize>(block.size()));
  // Fail at the first lost byte, not after the rest of the run.
  if (!out_) throw std::runtime_error("writing " + file_.string() + " failed (disk full?)");
}

void PcapngWriter::close() {
  if (!out_.is_open()) return;
  out_.close();
  if (!out_) throw std::runtime_error("writing " + file_.string() + " failed (disk full?)");
}

}  // namespace hil::harness
