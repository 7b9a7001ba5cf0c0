// Fuzz target: the campaign spec loader (hil::harness::load_campaign_spec, harness/campaign) on a spec
// the target writes to <scratch>/campaigns/spec.yaml. The scratch folder links every shipped scenario,
// so the shipped specs' `scenario: ../x.yaml` rows load real scenarios (with the profiles of
// virtual-device/profiles), and mutations reach the rows, the paper figures and the pass criteria.
// A rejection must be a ConfigError, std::runtime_error or std::invalid_argument with a message.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "hil/campaign/campaign.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path source(HIL_SOURCE_DIR);
  static const std::filesystem::path profiles = source / "virtual-device" / "profiles";
  static const std::filesystem::path spec = [] {
    hil_fuzz::link_files(source / "scenarios", hil_fuzz::scratch_dir());
    std::filesystem::create_directories(hil_fuzz::scratch_dir() / "campaigns");
    return hil_fuzz::scratch_dir() / "campaigns" / "spec.yaml";
  }();
  hil_fuzz::write_bytes(spec, data, size);
  hil_fuzz::expect_clean_rejection([&] { (void)hil::harness::load_campaign_spec(spec, profiles); });
  return 0;
}
