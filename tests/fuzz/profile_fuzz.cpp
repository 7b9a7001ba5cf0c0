// Fuzz target: the device-profile loader (hil::harness::load_profile, harness/run) on a profile file the
// target writes into a scratch folder. A rejection must be a ConfigError, std::runtime_error or
// std::invalid_argument with a message; anything else is a bug.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "hil/run/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = hil_fuzz::scratch_dir() / "profile.yaml";
  hil_fuzz::write_bytes(file, data, size);
  hil_fuzz::expect_clean_rejection([&] { (void)hil::harness::load_profile(file); });
  return 0;
}
