// RunOptions::pose_twin_dir, the shortcut of fault campaign trials: a run whose decoded scans and truth are
// its golden twin's takes the twin's pose instead of reconstructing it, and that pose is the same bits as
// the one it would have computed; a run whose scans differ reconstructs its own.
#include <gtest/gtest.h>

#include "../run_helpers.hpp"
#include "hil/run/fault_section.hpp"
#include "hil/run/runner.hpp"

namespace {

using hil::test::read_file;
using hil::test::scratch;

const std::filesystem::path kSource = HIL_SOURCE_DIR;

hil::harness::Scenario scenario(const std::string& fault) {
  auto s = hil::harness::load_scenario(kSource / "scenarios/rotation_60deg_1hz.yaml",
                                       kSource / "virtual-device/profiles", 3);
  s.duration_s = 2;
  if (!fault.empty()) hil::harness::add_faults(s, {hil::harness::parse_fault_option(fault)});
  return s;
}

nlohmann::json run(const hil::harness::Scenario& s, const std::filesystem::path& dir, bool plots,
                   const std::filesystem::path& twin = {}) {
  hil::harness::RunOptions options;
  options.transport = hil::transport::Kind::inproc;
  options.out_dir = dir;
  options.plots = plots;
  options.pose_twin_dir = twin;
  return hil::harness::run_scenario(s, options).summary;
}

class PoseFromTwin : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    twin_ = new std::filesystem::path(scratch("twin"));
    run(scenario(""), *twin_, true);
  }
  static void TearDownTestSuite() { delete twin_; }
  static std::filesystem::path* twin_;
};
std::filesystem::path* PoseFromTwin::twin_ = nullptr;

TEST_F(PoseFromTwin, ALatentFaultTakesTheTwinsPoseWhichIsTheOneItWouldCompute) {
  // An NVM bit flip stays latent until the next boot: the stream is the twin's.
  const std::string fault = "kind=nvm_bit_flip,target=nvm,start_s=0.5,offset=200,bit=4";
  const auto shortcut_dir = scratch("latent-shortcut"), computed_dir = scratch("latent-computed");
  auto shortcut = run(scenario(fault), shortcut_dir, false, *twin_);
  auto computed = run(scenario(fault), computed_dir, false);
  ASSERT_EQ(read_file(shortcut_dir / "samples.csv"), read_file(*twin_ / "samples.csv"));
  ASSERT_TRUE(shortcut["pose"].contains("from_twin")) << shortcut["pose"].dump();
  EXPECT_FALSE(computed["pose"].contains("from_twin"));
  EXPECT_EQ(read_file(shortcut_dir / "pose.csv"), read_file(computed_dir / "pose.csv"));
  shortcut["pose"].erase("from_twin");
  EXPECT_EQ(shortcut["pose"], computed["pose"]);
  EXPECT_EQ(shortcut["status"], "ok");
}

TEST_F(PoseFromTwin, AFaultThatChangesTheScansReconstructsItsOwnPose) {
  const std::string fault = "kind=sensor_offset_step,target=gyro_z,start_s=0.5,value=0.3";
  const auto dir = scratch("deviating");
  const auto summary = run(scenario(fault), dir, false, *twin_);
  EXPECT_FALSE(summary["pose"].contains("from_twin"));
  EXPECT_NE(read_file(dir / "pose.csv"), read_file(*twin_ / "pose.csv"));
  EXPECT_GT(summary["pose"]["solver"]["steps"].get<double>(), 0);
}

TEST_F(PoseFromTwin, WithPlotsOnTheTwinIsNotUsed) {
  const auto dir = scratch("plots");
  const auto summary = run(scenario("kind=nvm_bit_flip,target=nvm,start_s=0.5,offset=200,bit=4"), dir, true, *twin_);
  EXPECT_FALSE(summary["pose"].contains("from_twin")) << "the plots need the reconstructed rows";
  EXPECT_TRUE(std::filesystem::exists(dir / "pose.svg"));
}

}  // namespace
