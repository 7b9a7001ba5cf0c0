// The NVM image: CRC-32, round trip, layout offsets, every corruption detected with its own code, and
// the nominal values on a missing or corrupt image.
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "fake_hal.hpp"
#include "fw_crc32.h"
#include "fw_error.h"
#include "fw_nvm.h"

namespace {

using Image = std::array<std::uint8_t, FW_NVM_IMAGE_BYTES>;

fw_nvm_contents_t sample_contents() {
  fw_nvm_contents_t c;
  fw_nvm_nominal(&c);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      c.accelerometer.matrix[r][k] = 0.01f * static_cast<float>(1 + r * 3 + k);
      c.gyroscope.matrix[r][k] = -0.2f * static_cast<float>(1 + r * 3 + k);
    }
    c.accelerometer.offset[r] = -24.5f + static_cast<float>(r);
    c.gyroscope.offset[r] = 373.0f - static_cast<float>(r);
  }
  c.thermal.count = 4;
  for (unsigned i = 0; i < 4; ++i) {
    c.thermal.points[i] = {5.0f + 10.0f * static_cast<float>(i),
                           {0.001f * static_cast<float>(i), -0.002f, 0.0005f * static_cast<float>(i)}};
  }
  return c;
}

Image serialise(const fw_nvm_contents_t& c) {
  Image image{};
  EXPECT_EQ(fw_nvm_serialise(&c, image.data(), image.size()), static_cast<int>(FW_NVM_IMAGE_BYTES));
  return image;
}

void put_u32(std::uint8_t* out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// Re-seals the CRC after a deliberate edit, so that the check behind the CRC is what is tested.
void reseal(Image& image) { put_u32(&image[FW_NVM_OFFSET_CRC], fw_crc32(image.data(), FW_NVM_OFFSET_CRC)); }

class FwNvm : public ::testing::Test {
 protected:
  void SetUp() override { fake_hal::reset(); }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }
};

TEST_F(FwNvm, Crc32CheckValueAndPieces) {
  const char* text = "123456789";
  EXPECT_EQ(fw_crc32(reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926u);
  EXPECT_EQ(fw_crc32(nullptr, 0), 0u);
  std::uint32_t state = fw_crc32_update(FW_CRC32_INIT, reinterpret_cast<const std::uint8_t*>(text), 4);
  state = fw_crc32_update(state, reinterpret_cast<const std::uint8_t*>(text) + 4, 5);
  EXPECT_EQ(fw_crc32_final(state), 0xCBF43926u);
}

TEST_F(FwNvm, RoundTripIsBitExact) {
  const auto c = sample_contents();
  const auto image = serialise(c);
  fw_nvm_contents_t back;
  std::memset(&back, 0xCC, sizeof back);
  ASSERT_EQ(fw_nvm_parse(image.data(), image.size(), &back), FW_OK);
  EXPECT_EQ(std::memcmp(&back.accelerometer, &c.accelerometer, sizeof c.accelerometer), 0);
  EXPECT_EQ(std::memcmp(&back.gyroscope, &c.gyroscope, sizeof c.gyroscope), 0);
  ASSERT_EQ(back.thermal.count, 4);
  for (unsigned i = 0; i < 4; ++i) {
    EXPECT_EQ(back.thermal.points[i].temperature_c, c.thermal.points[i].temperature_c);
    for (unsigned g = 0; g < 3; ++g) {
      EXPECT_EQ(back.thermal.points[i].gyro_offset_v[g], c.thermal.points[i].gyro_offset_v[g]);
    }
  }
}

TEST_F(FwNvm, LayoutIsTheDocumentedOne) {
  const auto c = sample_contents();
  const auto image = serialise(c);
  EXPECT_EQ(FW_NVM_IMAGE_BYTES, 368u);
  EXPECT_EQ(FW_NVM_PAYLOAD_BYTES, 356u);
  const std::array<std::uint8_t, 8> header{'I', 'M', 'U', 'C', 0x01, 0x00, 0x64, 0x01};  // version 1, 356
  EXPECT_TRUE(std::equal(header.begin(), header.end(), image.begin()));
  auto f32_at = [&](std::size_t offset) {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits |= std::uint32_t{image[offset + i]} << (8 * i);
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  };
  EXPECT_EQ(f32_at(8), c.accelerometer.matrix[0][0]);
  EXPECT_EQ(f32_at(8 + 4 * 5), c.accelerometer.matrix[1][2]);  // row-major
  EXPECT_EQ(f32_at(44), c.accelerometer.offset[0]);
  EXPECT_EQ(f32_at(56 + 4 * 8), c.gyroscope.matrix[2][2]);
  EXPECT_EQ(f32_at(92 + 8), c.gyroscope.offset[2]);
  EXPECT_EQ(image[104], 4);
  EXPECT_EQ(image[105] | image[106] | image[107], 0);
  EXPECT_EQ(f32_at(108 + 16 * 3), c.thermal.points[3].temperature_c);
  EXPECT_EQ(f32_at(108 + 16 * 3 + 4 * 3), c.thermal.points[3].gyro_offset_v[2]);
  for (std::size_t i = 108 + 16 * 4; i < FW_NVM_OFFSET_CRC; ++i) {
    EXPECT_EQ(image[i], 0) << "unused rows are zero, byte " << i;
  }
  std::uint32_t crc = 0;
  for (int i = 0; i < 4; ++i) crc |= std::uint32_t{image[364 + i]} << (8 * i);
  EXPECT_EQ(crc, fw_crc32(image.data(), 364));
}

TEST_F(FwNvm, EveryCorruptionHasItsOwnCode) {
  const auto good = serialise(sample_contents());
  fw_nvm_contents_t out;
  std::set<int> codes;
  auto expect = [&](const Image& image, std::size_t len, int code, const char* what) {
    EXPECT_EQ(fw_nvm_parse(image.data(), len, &out), code) << what;
    codes.insert(code);
  };

  Image blank;
  blank.fill(0xFF);
  expect(blank, blank.size(), FW_ERR_NVM_BLANK, "erased flash");
  blank.fill(0x00);
  expect(blank, blank.size(), FW_ERR_NVM_BLANK, "zeroed");

  auto image = good;
  image[2] = 'X';
  expect(image, image.size(), FW_ERR_NVM_MAGIC, "magic");

  image = good;
  image[4] = 2;
  reseal(image);
  expect(image, image.size(), FW_ERR_NVM_VERSION, "version 2");
  image = good;
  image[5] = 1;  // version 257
  expect(image, image.size(), FW_ERR_NVM_VERSION, "version 257");

  image = good;
  image[6] = 0x63;  // 355
  reseal(image);
  expect(image, image.size(), FW_ERR_NVM_LENGTH, "length 355");
  image = good;
  image[7] = 0xFF;
  expect(image, image.size(), FW_ERR_NVM_LENGTH, "length 0xFF64");

  expect(good, 7, FW_ERR_NVM_TRUNCATED, "shorter than a header");
  expect(good, FW_NVM_IMAGE_BYTES - 1, FW_ERR_NVM_TRUNCATED, "one byte short");
  expect(good, 8, FW_ERR_NVM_TRUNCATED, "header only");

  image = good;
  image[FW_NVM_OFFSET_CRC] ^= 0x01;
  expect(image, image.size(), FW_ERR_NVM_CRC, "CRC byte");

  image = good;
  image[8 + 4 * 4 + 3] = 0x7F;  // accelerometer matrix[1][1]: exponent all ones, NaN or inf
  image[8 + 4 * 4 + 2] = 0xC0;
  reseal(image);
  expect(image, image.size(), FW_ERR_NVM_CONTENT, "NaN in a matrix");
  image = good;
  image[104] = 0;
  reseal(image);
  expect(image, image.size(), FW_ERR_NVM_CONTENT, "empty table");
  image = good;
  image[104] = 17;
  reseal(image);
  expect(image, image.size(), FW_ERR_NVM_CONTENT, "17 rows");
  image = good;
  image[106] = 1;
  reseal(image);
  expect(image, image.size(), FW_ERR_NVM_CONTENT, "reserved byte");
  image = good;
  std::copy(&good[108], &good[112], &image[108 + 16]);  // row 1 temperature = row 0's
  reseal(image);
  expect(image, image.size(), FW_ERR_NVM_CONTENT, "temperatures not increasing");

  EXPECT_EQ(codes.size(), 7u) << "blank, magic, version, length, truncated, CRC, content";
  for (int code : codes) {
    EXPECT_LT(code, 0);
  }
}

TEST_F(FwNvm, EverySingleBitFlipIsDetected) {
  const auto good = serialise(sample_contents());
  fw_nvm_contents_t out;
  for (std::size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto image = good;
      image[byte] ^= static_cast<std::uint8_t>(1u << bit);
      ASSERT_LT(fw_nvm_parse(image.data(), image.size(), &out), 0) << "byte " << byte << " bit " << bit;
    }
  }
}

TEST_F(FwNvm, ErrorLeavesTheOutputUntouchedAndTrailingBytesAreIgnored) {
  const auto good = serialise(sample_contents());
  fw_nvm_contents_t out;
  std::memset(&out, 0x5A, sizeof out);
  const auto before = out;
  auto image = good;
  image[200] ^= 0x80;
  ASSERT_EQ(fw_nvm_parse(image.data(), image.size(), &out), FW_ERR_NVM_CRC);
  EXPECT_EQ(std::memcmp(&out, &before, sizeof out), 0);

  std::vector<std::uint8_t> page(2048, 0xFF);  // an NVM page larger than the image
  std::copy(good.begin(), good.end(), page.begin());
  EXPECT_EQ(fw_nvm_parse(page.data(), page.size(), &out), FW_OK);
}

TEST_F(FwNvm, LoadFallsBackToNominalValues) {
  fw_nvm_contents_t nominal;
  fw_nvm_nominal(&nominal);
  ASSERT_EQ(fw_nvm_validate(&nominal), FW_OK);
  // Nominal: 0.011971 m/s^2 and 0.18219 deg/s per code, zero at code 2047.5.
  EXPECT_NEAR(nominal.accelerometer.matrix[0][0], 5.0 / 4096 / 10 / 0.1 * 9.80665, 1e-7);
  EXPECT_NEAR(nominal.gyroscope.matrix[2][2], 5.0 / 4096 / 10 / 0.00067, 1e-5);
  EXPECT_EQ(nominal.gyroscope.matrix[0][1], 0.0f);
  EXPECT_NEAR(nominal.accelerometer.matrix[1][1] * 2047.5f + nominal.accelerometer.offset[1], 0.0, 1e-5);

  Image blank;
  blank.fill(0xFF);
  fw_nvm_contents_t out = sample_contents();
  EXPECT_EQ(fw_nvm_load(blank.data(), blank.size(), &out), FW_ERR_NVM_BLANK);
  EXPECT_EQ(std::memcmp(&out, &nominal, sizeof out), 0);
  EXPECT_EQ(fw_nvm_load(nullptr, 0, &out), FW_ERR_ARG);  // no NVM at all
  EXPECT_EQ(std::memcmp(&out, &nominal, sizeof out), 0);

  const auto c = sample_contents();
  const auto image = serialise(c);
  EXPECT_EQ(fw_nvm_load(image.data(), image.size(), &out), FW_OK);
  EXPECT_EQ(out.thermal.count, 4);
}

TEST_F(FwNvm, SerialiseRefusesWhatParseWouldRefuse) {
  Image image{};
  auto c = sample_contents();
  EXPECT_EQ(fw_nvm_serialise(&c, image.data(), image.size() - 1), FW_ERR_BUFFER_TOO_SMALL);
  EXPECT_EQ(fw_nvm_serialise(nullptr, image.data(), image.size()), FW_ERR_ARG);
  c.gyroscope.offset[1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(fw_nvm_serialise(&c, image.data(), image.size()), FW_ERR_NVM_CONTENT);
  c = sample_contents();
  c.thermal.count = 0;
  EXPECT_EQ(fw_nvm_serialise(&c, image.data(), image.size()), FW_ERR_NVM_CONTENT);
}

}  // namespace
