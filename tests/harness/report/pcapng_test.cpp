// The pcapng writer and reader (docs/radio-channel.md, "The capture"): the exact bytes of each block,
// the round trip, and refused files.
#include "hil/report/pcapng.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "hil/report/file_io.hpp"

namespace {

using hil::harness::PcapngReader;
using hil::harness::PcapngWriter;

std::filesystem::path scratch_dir() {
  return std::filesystem::temp_directory_path() / ("hil-pcapng-test-" + std::to_string(::getpid()));
}

std::filesystem::path scratch(const std::string& name) {
  std::filesystem::create_directories(scratch_dir());
  return scratch_dir() / name;
}

// The scratch folder goes when the tests end.
const struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ignored;
    std::filesystem::remove_all(scratch_dir(), ignored);
  }
} cleanup;

std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  for (const char c : bytes) {
    const auto b = static_cast<uint8_t>(c);
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

TEST(Pcapng, BlocksAreLaidOutAsDocumented) {
  const auto file = scratch("layout.pcapng");
  {
    PcapngWriter w(file, "hil");
    EXPECT_EQ(w.add_interface(147, "up", "d"), 0u);
    const std::vector<uint8_t> bytes = {0xEB, 0x90, 0x11};
    w.write_packet(0, 0x0000000100000002ull, bytes, "");
    w.write_packet(0, 5, bytes, "bit 0 flipped");
    w.close();
  }
  const std::string s = hex(hil::harness::read_file(file));
  // SHB: type, length 40, magic, 1.0, section length -1, shb_userappl "hil" padded, end of options, length.
  const std::string shb = "0A0D0D0A" "28000000" "4D3C2B1A" "0100" "0000" "FFFFFFFFFFFFFFFF" "04000300" "68696C00"
                          "00000000" "28000000";
  // IDB: type 1, length 48, link type 147, reserved, snap length 0, if_name "up", if_description "d",
  // if_tsresol 9, end of options, length.
  const std::string idb = "01000000" "30000000" "9300" "0000" "00000000" "02000200" "75700000" "03000100" "64000000"
                          "09000100" "09000000" "00000000" "30000000";
  // EPB: type 6, length 36, interface 0, time high, low, captured 3, original 3, data padded, length.
  const std::string epb1 = "06000000" "24000000" "00000000" "01000000" "02000000" "03000000" "03000000" "EB901100"
                           "24000000";
  // With opt_comment (13 bytes, padded to 16) and the end of options: 36 + 4 + 16 + 4 = 60.
  const std::string epb2 = "06000000" "3C000000" "00000000" "00000000" "05000000" "03000000" "03000000" "EB901100"
                           "01000D00" "6269742030206666C6970706564000000" "00000000" "3C000000";
  EXPECT_EQ(s.substr(0, shb.size()), shb);
  EXPECT_EQ(s.substr(shb.size(), idb.size()), idb);
  EXPECT_EQ(s.substr(shb.size() + idb.size(), epb1.size()), epb1);
  EXPECT_EQ(s.size(), shb.size() + idb.size() + epb1.size() + 120);
}

TEST(Pcapng, ReaderReadsWhatTheWriterWrote) {
  const auto file = scratch("round.pcapng");
  {
    PcapngWriter w(file, "hil");
    w.add_interface(147, "a", "first");
    w.add_interface(147, "b", "second");
    for (uint32_t i = 0; i < 50; ++i) {
      std::vector<uint8_t> bytes(i, static_cast<uint8_t>(i));
      w.write_packet(i % 2, 1000 * i, bytes, i % 3 ? "" : "comment " + std::to_string(i));
    }
    w.close();
  }
  PcapngReader r(file);
  for (uint32_t i = 0; i < 50; ++i) {
    const auto p = r.next();
    ASSERT_TRUE(p);
    EXPECT_EQ(p->interface, i % 2);
    EXPECT_EQ(p->timestamp, 1000u * i);
    EXPECT_EQ(p->bytes, std::vector<uint8_t>(i, static_cast<uint8_t>(i)));
    EXPECT_EQ(p->comment, i % 3 ? "" : "comment " + std::to_string(i));
  }
  EXPECT_FALSE(r.next());
  ASSERT_EQ(r.interfaces().size(), 2u);
  EXPECT_EQ(r.interfaces()[1].name, "b");
  EXPECT_EQ(r.interfaces()[1].description, "second");
  EXPECT_EQ(r.interfaces()[1].link_type, 147);
  EXPECT_EQ(r.interfaces()[1].tsresol_exponent, 9);
}

TEST(Pcapng, TruncatedAndForeignFilesAreRefusedWithTheOffset) {
  const auto file = scratch("cut.pcapng");
  {
    PcapngWriter w(file, "hil");
    w.add_interface(147, "a", "x");
    w.write_packet(0, 1, std::vector<uint8_t>(10, 1), "");
    w.close();
  }
  const std::string whole = hil::harness::read_file(file);
  hil::harness::write_file(file, whole.substr(0, whole.size() - 3));
  PcapngReader cut(file);
  try {
    cut.next();
    FAIL() << "a truncated block was read";
  } catch (const hil::harness::PcapngFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("byte 88: truncated block"), std::string::npos) << e.what();
  }
  hil::harness::write_file(file, "\xD4\xC3\xB2\xA1 a classic pcap file, not pcapng");
  EXPECT_THROW(PcapngReader{file}, hil::harness::PcapngFormatError);
  EXPECT_THROW(PcapngWriter(scratch("no/such/dir/x.pcapng"), "hil"), std::runtime_error);
}

}  // namespace

namespace {

// Overwritten and cut files: every one is read to its end or refused with PcapngFormatError, never a crash
// (run under the sanitizers in CI).
TEST(Pcapng, OverwrittenAndCutFilesAreReadOrRefusedNeverACrash) {
  const auto file = scratch("mutate.pcapng");
  {
    PcapngWriter w(file, "hil");
    w.add_interface(147, "a", "x");
    for (uint32_t i = 0; i < 20; ++i) w.write_packet(0, i, std::vector<uint8_t>(i + 1, 0xEB), i % 2 ? "c" : "");
    w.close();
  }
  const std::string whole = hil::harness::read_file(file);
  uint64_t state = 12345, refused = 0, read = 0;
  auto next = [&] { return state = state * 6364136223846793005ull + 1442695040888963407ull, state >> 33; };
  for (int trial = 0; trial < 3000; ++trial) {
    std::string bytes = whole;
    for (int k = 0; k < 1 + trial % 4; ++k) bytes[next() % bytes.size()] = static_cast<char>(next());
    if (trial % 3 == 0) bytes.resize(next() % bytes.size());
    hil::harness::write_file(file, bytes);
    try {
      PcapngReader r(file);
      while (r.next()) {
      }
      ++read;
    } catch (const hil::harness::PcapngFormatError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0u);
  EXPECT_GT(read, 0u);
}

}  // namespace
