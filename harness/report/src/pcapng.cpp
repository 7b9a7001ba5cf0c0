#include "hil/report/pcapng.hpp"

#include <stdexcept>

namespace hil::harness {
namespace {

constexpr uint32_t kSectionHeader = 0x0A0D0D0A, kInterfaceDescription = 1, kSimplePacket = 3,
                   kEnhancedPacket = 6, kByteOrderMagic = 0x1A2B3C4D;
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

uint16_t get16(const std::string& s, size_t at) {
  return static_cast<uint16_t>(static_cast<uint8_t>(s[at]) | (static_cast<uint8_t>(s[at + 1]) << 8));
}
uint32_t get32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(s[at + static_cast<size_t>(i)]);
  return v;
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

PcapngReader::PcapngReader(const std::filesystem::path& file) : file_(file) {
  in_.open(file, std::ios::binary);
  if (!in_) throw std::runtime_error("cannot read " + file.string());
  std::error_code ec;
  file_bytes_ = std::filesystem::file_size(file, ec);
  if (ec) throw std::runtime_error("cannot read " + file.string() + " (" + ec.message() + ")");
  uint32_t type = 0;
  std::string body;
  uint64_t offset = 0;
  if (!read_block(type, body, offset) || type != kSectionHeader) fail(0, "not a pcapng file (no Section Header Block)");
}

void PcapngReader::fail(uint64_t offset, const std::string& what) const {
  throw PcapngFormatError(file_.string() + ": byte " + std::to_string(offset) + ": " + what);
}

// Reads one whole block: false at a clean end of file.
bool PcapngReader::read_block(uint32_t& type, std::string& body, uint64_t& offset) {
  offset = offset_;
  char head[8];
  in_.read(head, 8);
  if (in_.gcount() == 0) return false;
  if (in_.gcount() < 8) fail(offset, "truncated block header");
  const std::string h(head, 8);
  type = get32(h, 0);
  if (type == kSectionHeader) {
    if (offset != 0) fail(offset, "a second section: only one is read");
  }
  const uint32_t total = get32(h, 4);
  if (total < 12 || total % 4 != 0) fail(offset, "block length " + std::to_string(total) + " is not a multiple of 4 >= 12");
  // Checked before allocating: a corrupt length must not ask for gigabytes.
  if (offset + total > file_bytes_) fail(offset, "truncated block (its length " + std::to_string(total) + " runs past the end of the file)");
  body.assign(total - 8, '\0');
  in_.read(body.data(), static_cast<std::streamsize>(body.size()));
  if (static_cast<size_t>(in_.gcount()) != body.size()) fail(offset, "truncated block");
  if (get32(body, body.size() - 4) != total) fail(offset, "trailing block length differs from the leading one");
  body.resize(body.size() - 4);
  offset_ += total;
  if (type == kSectionHeader) {
    if (body.size() < 16) fail(offset, "Section Header Block too short");
    if (get32(body, 0) != kByteOrderMagic) fail(offset, "byte-order magic is not 0x1A2B3C4D little-endian");
    if (get16(body, 4) != 1) fail(offset, "section version " + std::to_string(get16(body, 4)) + " (only 1.x is read)");
  }
  return true;
}

std::optional<PcapngPacket> PcapngReader::next() {
  uint32_t type = 0;
  std::string body;
  uint64_t offset = 0;
  while (read_block(type, body, offset)) {
    // Options: code, length, value padded to 4, from `at` to the end of the body.
    auto options = [&](size_t at, auto&& each) {
      while (at + 4 <= body.size()) {
        const uint16_t code = get16(body, at), length = get16(body, at + 2);
        if (code == kOptEnd) return;
        if (at + 4 + length > body.size()) fail(offset, "option " + std::to_string(code) + " runs past its block");
        each(code, body.substr(at + 4, length));
        at += 4 + ((length + 3u) & ~3u);
      }
    };
    if (type == kInterfaceDescription) {
      if (body.size() < 8) fail(offset, "Interface Description Block too short");
      PcapngInterface i;
      i.link_type = get16(body, 0);
      options(8, [&](uint16_t code, const std::string& value) {
        if (code == kIfName) i.name = value;
        if (code == kIfDescription) i.description = value;
        if (code == kIfTsresol && value.size() == 1) {
          if (static_cast<uint8_t>(value[0]) & 0x80) fail(offset, "if_tsresol in powers of 2 is not read");
          i.tsresol_exponent = static_cast<uint8_t>(value[0]);
        }
      });
      interfaces_.push_back(i);
    } else if (type == kEnhancedPacket) {
      if (body.size() < 20) fail(offset, "Enhanced Packet Block too short");
      PcapngPacket p;
      p.file_offset = offset;
      p.interface = get32(body, 0);
      if (p.interface >= interfaces_.size()) fail(offset, "interface " + std::to_string(p.interface) + " not described");
      p.timestamp = (static_cast<uint64_t>(get32(body, 4)) << 32) | get32(body, 8);
      const uint32_t captured = get32(body, 12);
      if (20 + static_cast<size_t>(captured) > body.size()) fail(offset, "captured length runs past its block");
      p.bytes.assign(body.begin() + 20, body.begin() + 20 + captured);
      options(20 + ((captured + 3u) & ~3u), [&](uint16_t code, const std::string& value) {
        if (code == kOptComment) p.comment = value;
      });
      return p;
    } else if (type == kSimplePacket) {
      if (body.size() < 4 || interfaces_.empty()) fail(offset, "Simple Packet Block without interface 0");
      PcapngPacket p;
      p.file_offset = offset;
      const uint32_t original = get32(body, 0);
      const size_t captured = std::min<size_t>(original, body.size() - 4);
      p.bytes.assign(body.begin() + 4, body.begin() + 4 + static_cast<long>(captured));
      return p;
    }
  }
  return std::nullopt;
}

}  // namespace hil::harness
