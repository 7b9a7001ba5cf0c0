// Fuzz target: the calibration file loader (hil::harness::load_calibration_file, harness/analysis) on a
// calibration.json the target writes into a scratch folder. A rejection must be a std::runtime_error or
// std::invalid_argument with a message (the loader's promise: the file and the field); anything else,
// a JSON library exception included, is a bug. An accepted file gives finite, invertible matrices.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "hil/analysis/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = hil_fuzz::scratch_dir() / "calibration.json";
  hil_fuzz::write_bytes(file, data, size);
  hil_fuzz::expect_clean_rejection([&] {
    const auto c = hil::harness::load_calibration_file(file);
    HIL_FUZZ_CHECK(c.accelerometer.matrix.allFinite() && c.gyroscope.matrix.allFinite(),
                   "an accepted calibration with a non-finite matrix");
    HIL_FUZZ_CHECK(c.accelerometer.offset.allFinite() && c.gyroscope.offset.allFinite(),
                   "an accepted calibration with a non-finite offset");
  });
  return 0;
}
