// Fuzz target: the scenario loader (hil::harness::load_scenario, harness/run) on a scenario file the
// target writes into a scratch folder. Named profiles and board layouts resolve in the shipped
// virtual-device/profiles, and files named by path beside it (tests/fuzz/data), so that a mutated scenario reaches the profile, layout, motion, firmware and
// reconstruction sections. A rejection must be a ConfigError, std::runtime_error or
// std::invalid_argument with a message; anything else is a bug.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "hil/run/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path profiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device" / "profiles";
  // Beside the scenario: the test suite's firmware scenarios and profiles (profile: zeroing_test.yaml),
  // a calibration file and an NVM image, under the names the corpus uses.
  static const std::filesystem::path file = [] {
    const std::filesystem::path data = std::filesystem::path(HIL_SOURCE_DIR) / "tests" / "fuzz" / "data";
    hil_fuzz::link_files(std::filesystem::path(HIL_SOURCE_DIR) / "tests" / "harness" / "run" / "firmware",
                         hil_fuzz::scratch_dir());
    hil_fuzz::link_files(data, hil_fuzz::scratch_dir());
    return hil_fuzz::scratch_dir() / "scenario.yaml";
  }();
  hil_fuzz::write_bytes(file, data, size);
  hil_fuzz::expect_clean_rejection([&] { (void)hil::harness::load_scenario(file, profiles); });
  return 0;
}
