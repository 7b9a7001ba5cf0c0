// Firmware A/B: `hil test --baseline-firmware` against hil-firmware-scan4ms, the second build whose one
// documented difference is a 4 ms default scan period, names that difference at its place (the boot
// status packet's scan period, 5000 against 4000 us, at t = 0); against the same build it finds nothing.
#include <gtest/gtest.h>

#include "../run_helpers.hpp"

namespace {

using hil::test::hil;
using hil::test::hil_command;
using hil::test::read_file;
using hil::test::scratch;

const std::string kSampling = "scenarios/regression/sampling.yaml";

TEST(FirmwareAB, TheSecondBuildsScanPeriodIsNamedAtTheBootStatusPacket) {
  const auto dir = scratch("ab-scan4ms");
  const auto r = hil_command("test " + kSampling + " --baseline-firmware " + std::string(HIL_BIN_DIR) +
                                 "/hil-firmware-scan4ms --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 0) << "the verdict is the firmware under test's\n" << r.out << r.err;
  const std::string expected = "first divergence: stream status, record 0, t = 0 s, packet sequence 0, "
                               "scan_period_us: 5000 (A) vs 4000 (B)";
  EXPECT_NE(r.out.find("A/B reg_sampling: " + expected), std::string::npos) << r.out;
  const auto suite = nlohmann::json::parse(read_file(dir / "suite.json"));
  const auto& baseline = suite["scenarios"][0]["baseline"];
  EXPECT_EQ(baseline["first_divergence"], expected);
  // At 250 Hz the baseline sends 25 % more sample packets: its own expectation on the count fails.
  EXPECT_EQ(baseline["result"], "failed");
  const auto streams = baseline["streams_differing"].get<std::vector<std::string>>();
  for (const char* s : {"radio", "scans", "status"}) EXPECT_NE(std::find(streams.begin(), streams.end(), s), streams.end()) << s;
  for (const char* s : {"truth", "acks"}) EXPECT_EQ(std::find(streams.begin(), streams.end(), s), streams.end()) << s;
  EXPECT_TRUE(std::filesystem::exists(dir / "baseline" / "reg_sampling" / "summary.json"));
  const std::string md = read_file(dir / "summary.md");
  EXPECT_NE(md.find("## Against the baseline firmware"), std::string::npos) << md;
  EXPECT_NE(md.find("| reg_sampling | passed | failed | radio, scans, status, pose |"), std::string::npos) << md;
}

TEST(FirmwareAB, TheSameBuildAsBaselineIsTheSameEverywhere) {
  const auto dir = scratch("ab-same");
  const auto r = hil_command("test " + kSampling + " --firmware " + std::string(HIL_BIN_DIR) + "/hil-firmware --baseline-firmware " +
                                 std::string(HIL_BIN_DIR) + "/hil-firmware --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("A/B reg_sampling: same as the baseline"), std::string::npos) << r.out;
}

TEST(FirmwareAB, RunWithAnotherFirmwareAndBadPaths) {
  const auto dir = scratch("ab-run");
  const auto r = hil(kSampling + " --quiet --firmware " + std::string(HIL_BIN_DIR) + "/hil-firmware-scan4ms --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 1) << "sampling.yaml expects 200 Hz: " << r.out << r.err;
  EXPECT_NE(r.out.find("FAIL firmware_status.scan_period_us"), std::string::npos) << r.out;
  const auto bad = hil(kSampling + " --firmware no/such/firmware --out " + (dir.string() + "-bad"), dir.string() + "-bad");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no/such/firmware is not an executable"), std::string::npos) << bad.err;
  const auto bad_suite = hil_command("test " + kSampling + " --baseline-firmware no/such/firmware --out " + (dir.string() + "-bad2"),
                                     dir.string() + "-bad2");
  EXPECT_EQ(bad_suite.exit_code, 2);
  EXPECT_NE(bad_suite.err.find("--baseline-firmware: no/such/firmware is not an executable"), std::string::npos) << bad_suite.err;
}

}  // namespace
