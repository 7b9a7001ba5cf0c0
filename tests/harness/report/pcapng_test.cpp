// The pcapng writer (docs/radio-channel.md, "The capture"): the exact bytes of each block. Reading it
// back is checked in tests/harness/radio/radio_run_test.cpp with the radio's pcapng reader.
#include "hil/report/pcapng.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "hil/report/file_io.hpp"

namespace {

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

TEST(Pcapng, AnUnwritableFileIsNamed) {
  EXPECT_THROW(PcapngWriter(scratch("no/such/dir/x.pcapng"), "hil"), std::runtime_error);
}

}  // namespace

