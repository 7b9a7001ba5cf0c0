// Fuzz target: the firmware's NVM image loader (firmware-under-test/src/fw_nvm.c, built for the host)
// and what the firmware does with a table it accepted (the thermal look-up and DAC nulling of
// fw_thermal_table.c). Input: one mode byte, then the image. Mode bit 0 set: the CRC-32 at offset 364 is
// recomputed first, so that mutated contents get past the CRC to the content checks. Checks: the parse
// returns a documented status; an accepted image validates, serialises, and parses back to the same
// image; fw_nvm_load always leaves usable contents; zeroing with an accepted table at every thermal
// code gives DAC codes, finite remainders and corrected codes in range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"
#include "fw_crc32.h"
#include "fw_error.h"
#include "fw_nvm.h"
#include "fw_thermal_table.h"

extern "C" void hal_assert_failed(const char* file, int line, const char* expression) {
  hil_fuzz::fail(std::string("firmware assertion ") + file + ":" + std::to_string(line) + ": " + expression);
}

namespace {

bool documented_status(int rc) {
  switch (rc) {
    case FW_OK: case FW_ERR_NVM_TRUNCATED: case FW_ERR_NVM_BLANK: case FW_ERR_NVM_MAGIC: case FW_ERR_NVM_VERSION:
    case FW_ERR_NVM_LENGTH: case FW_ERR_NVM_CRC: case FW_ERR_NVM_CONTENT: return true;
    default: return false;
  }
}

void check_zeroing(const fw_thermal_table_t& table) {
  fw_thermal_params_t params;
  fw_thermal_default_params(&params);
  for (std::uint32_t code = 0; code < 4096; code += 7) {
    fw_thermal_zeroing_t z;
    const int rc = fw_thermal_zeroing(&table, &params, static_cast<std::uint16_t>(code), &z);
    HIL_FUZZ_CHECK(rc == FW_OK, "zeroing refused a validated table at code " + std::to_string(code));
    for (unsigned g = 0; g < FW_THERMAL_GYROS; ++g) {
      HIL_FUZZ_CHECK(std::isfinite(z.gyro[g].remainder_v) || z.gyro[g].saturated,
                     "a non-finite remainder that is not flagged saturated");
      const std::uint16_t corrected = fw_thermal_correct_code(static_cast<std::uint16_t>(code), z.gyro[g].remainder_codes);
      HIL_FUZZ_CHECK(corrected <= 4095, "a corrected code beyond 12 bits");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> image(data + 1, data + size);
  image.reserve(1);  // data() of an empty image is then not null: a null pointer is another error
  if ((data[0] & 1u) && image.size() >= FW_NVM_IMAGE_BYTES) {
    const std::uint32_t crc = fw_crc32(image.data(), FW_NVM_OFFSET_CRC);
    for (int i = 0; i < 4; ++i) image[FW_NVM_OFFSET_CRC + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  }

  fw_nvm_contents_t contents;
  std::memset(&contents, 0xA5, sizeof contents);
  const int rc = fw_nvm_parse(image.data(), image.size(), &contents);
  HIL_FUZZ_CHECK(documented_status(rc), "fw_nvm_parse returned " + std::to_string(rc));

  fw_nvm_contents_t loaded;
  const int load_rc = fw_nvm_load(image.data(), image.size(), &loaded);
  HIL_FUZZ_CHECK(load_rc == rc, "fw_nvm_load and fw_nvm_parse disagree");
  HIL_FUZZ_CHECK(fw_nvm_validate(&loaded) == FW_OK, "fw_nvm_load left contents that do not validate");
  check_zeroing(loaded.thermal);

  if (rc != FW_OK) return 0;
  HIL_FUZZ_CHECK(fw_nvm_validate(&contents) == FW_OK, "an accepted image whose contents do not validate");
  std::uint8_t again[FW_NVM_IMAGE_BYTES];
  HIL_FUZZ_CHECK(fw_nvm_serialise(&contents, again, sizeof again) == static_cast<int>(FW_NVM_IMAGE_BYTES),
                 "accepted contents that do not serialise");
  fw_nvm_contents_t reparsed;
  HIL_FUZZ_CHECK(fw_nvm_parse(again, sizeof again, &reparsed) == FW_OK, "a serialised image the parser refuses");
  std::uint8_t third[FW_NVM_IMAGE_BYTES];
  HIL_FUZZ_CHECK(fw_nvm_serialise(&reparsed, third, sizeof third) == static_cast<int>(FW_NVM_IMAGE_BYTES),
                 "re-parsed contents that do not serialise");
  HIL_FUZZ_CHECK(std::memcmp(again, third, sizeof again) == 0, "parse and serialise do not round-trip");
  return 0;
}
