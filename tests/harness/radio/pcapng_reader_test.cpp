// The pcapng reader against captures built here from the agreed layout (docs/radio-debugging.md,
// "radio.pcapng"): every field read back, and cut, padded, overwritten or garbage files read as far as
// they go without a crash.
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hil/radio/pcapng_reader.hpp"

namespace hil::harness {
namespace {

using Bytes = std::vector<std::uint8_t>;

void put32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void option(Bytes& b, std::uint16_t code, const std::string& value) {
  put16(b, code);
  put16(b, static_cast<std::uint16_t>(value.size()));
  b.insert(b.end(), value.begin(), value.end());
  while (b.size() % 4) b.push_back(0);
}
void block(Bytes& out, std::uint32_t type, const Bytes& body) {
  put32(out, type);
  put32(out, static_cast<std::uint32_t>(body.size() + 12));
  out.insert(out.end(), body.begin(), body.end());
  put32(out, static_cast<std::uint32_t>(body.size() + 12));
}

Bytes section_header() {
  Bytes body;
  put32(body, 0x1A2B3C4D);
  put16(body, 1);
  put16(body, 0);
  put32(body, 0xFFFFFFFF);
  put32(body, 0xFFFFFFFF);
  option(body, 4, "hil");
  put32(body, 0);
  Bytes out;
  block(out, 0x0A0D0D0A, body);
  return out;
}

Bytes interface(const std::string& name) {
  Bytes body;
  put16(body, 147);
  put16(body, 0);
  put32(body, 0);
  option(body, 2, name);
  option(body, 3, "test");
  option(body, 9, std::string(1, '\x09'));
  put32(body, 0);
  Bytes out;
  block(out, 1, body);
  return out;
}

Bytes packet(std::uint32_t interface_id, std::uint64_t t_ns, const Bytes& data, const std::string& comment = "") {
  Bytes body;
  put32(body, interface_id);
  put32(body, static_cast<std::uint32_t>(t_ns >> 32));
  put32(body, static_cast<std::uint32_t>(t_ns));
  put32(body, static_cast<std::uint32_t>(data.size()));
  put32(body, static_cast<std::uint32_t>(data.size()));
  body.insert(body.end(), data.begin(), data.end());
  while (body.size() % 4) body.push_back(0);
  if (!comment.empty()) {
    option(body, 1, comment);
    put32(body, 0);
  }
  Bytes out;
  block(out, 6, body);
  return out;
}

Bytes capture() {
  Bytes out = section_header();
  for (const char* name : {"uplink-sent", "uplink-received", "downlink-sent", "downlink-received"}) {
    const Bytes idb = interface(name);
    out.insert(out.end(), idb.begin(), idb.end());
  }
  for (std::uint32_t i = 0; i < 12; ++i) {
    const Bytes data(5 + i, static_cast<std::uint8_t>(i));
    const Bytes epb = packet(i % 4, 1'000'000'000ull * 5 + i * 1000, data, i == 5 ? "bits 131, 133 flipped" : "");
    out.insert(out.end(), epb.begin(), epb.end());
  }
  return out;
}

std::vector<PcapngPacket> read_all(const Bytes& file, std::string* damage = nullptr) {
  std::istringstream in(std::string(file.begin(), file.end()));
  PcapngReader reader(in);
  std::vector<PcapngPacket> packets;
  while (auto p = reader.next()) packets.push_back(*p);
  if (damage) *damage = reader.damage();
  return packets;
}

TEST(PcapngReader, ReadsEveryFieldOfTheAgreedLayout) {
  std::string damage;
  const Bytes file = capture();
  std::istringstream in(std::string(file.begin(), file.end()));
  PcapngReader reader(in);
  std::vector<PcapngPacket> packets;
  while (auto p = reader.next()) packets.push_back(*p);
  EXPECT_EQ(reader.damage(), "");
  ASSERT_EQ(reader.interfaces().size(), 4u);
  EXPECT_EQ(reader.interfaces()[1].name, "uplink-received");
  EXPECT_EQ(reader.interfaces()[1].link_type, 147);
  EXPECT_EQ(reader.interfaces()[1].units_per_s, 1'000'000'000u);
  ASSERT_EQ(packets.size(), 12u);
  for (std::uint32_t i = 0; i < 12; ++i) {
    EXPECT_EQ(packets[i].frame, i + 1);
    EXPECT_EQ(packets[i].interface_id, i % 4);
    EXPECT_EQ(packets[i].timestamp_ns, static_cast<std::int64_t>(5'000'000'000ull + i * 1000));
    EXPECT_EQ(packets[i].data, Bytes(5 + i, static_cast<std::uint8_t>(i)));
  }
  EXPECT_EQ(packets[5].comment, "bits 131, 133 flipped");
  EXPECT_EQ(packets[4].comment, "");
}

TEST(PcapngReader, MicrosecondTimestampsByDefault) {
  PcapngInterface us;
  EXPECT_EQ(pcapng_timestamp_ns(us, 1'500'000), 1'500'000'000);
  PcapngInterface pow2;
  pow2.units_per_s = 1024;
  EXPECT_EQ(pcapng_timestamp_ns(pow2, 1536), 1'500'000'000);
}

TEST(PcapngReader, ACaptureCutAnywhereGivesTheWholeBlocksBeforeTheCut) {
  const Bytes file = capture();
  const std::size_t header_bytes = section_header().size();
  const std::vector<PcapngPacket> all = read_all(file);
  for (std::size_t cut = header_bytes; cut < file.size(); ++cut) {
    std::string damage;
    const auto packets = read_all(Bytes(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(cut)), &damage);
    ASSERT_LE(packets.size(), all.size());
    for (std::size_t i = 0; i < packets.size(); ++i) EXPECT_EQ(packets[i].data, all[i].data) << cut;
    // A cut inside a block is damage; a cut between blocks is an ordinary end.
    if (packets.size() < all.size() && damage.empty()) {
      const auto next_block = all[packets.size()].file_offset;
      EXPECT_LE(cut, next_block) << "a cut at " << cut << " inside a block went unreported";
    }
  }
}

TEST(PcapngReader, ACutSectionHeaderIsDamageAndANonCaptureIsRefused) {
  const Bytes file = capture();
  for (std::size_t cut = 0; cut < section_header().size(); ++cut) {
    std::istringstream in(std::string(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(cut)));
    PcapngReader reader(in);
    EXPECT_FALSE(reader.next()) << cut;
    EXPECT_NE(reader.damage(), "") << cut;
  }
  std::istringstream text("this is not a capture at all, just words\n");
  EXPECT_THROW(PcapngReader reader(text), std::invalid_argument);
}

TEST(PcapngReader, PaddingAfterTheLastBlockIsDamageAfterEveryPacket) {
  Bytes file = capture();
  file.insert(file.end(), 37, 0x00);
  std::string damage;
  EXPECT_EQ(read_all(file, &damage).size(), 12u);
  EXPECT_NE(damage, "");
}

TEST(PcapngReader, OverwrittenOrRandomBytesNeverCrashTheReader) {
  const Bytes good = capture();
  std::mt19937 random(7);
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes file = good;
    const int writes = 1 + static_cast<int>(random() % 8);
    for (int w = 0; w < writes; ++w) {
      file[section_header().size() + random() % (file.size() - section_header().size())] = static_cast<std::uint8_t>(random());
    }
    std::string damage;
    const auto packets = read_all(file, &damage);
    EXPECT_LE(packets.size(), 12u + 0u + 12u);  // never more blocks than the file can hold
  }
  for (int trial = 0; trial < 200; ++trial) {
    Bytes file = section_header();
    const std::size_t n = random() % 400;
    for (std::size_t i = 0; i < n; ++i) file.push_back(static_cast<std::uint8_t>(random()));
    read_all(file);
  }
}

TEST(PcapngReader, APacketOfAnUndescribedInterfaceIsDamage) {
  Bytes file = section_header();
  const Bytes epb = packet(2, 0, Bytes(3, 1));
  file.insert(file.end(), epb.begin(), epb.end());
  std::string damage;
  EXPECT_TRUE(read_all(file, &damage).empty());
  EXPECT_NE(damage.find("never described"), std::string::npos) << damage;
}

}  // namespace
}  // namespace hil::harness
