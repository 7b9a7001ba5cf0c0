// Forking a run (RunOptions::fork_nodes_at_ns, docs/protocol.md "Forking a run"): every node process
// forks at a quantum boundary and the run goes on with the clones. A fork changes no bit of a run's data
// files, and faults given with the Fork act as the same faults given with Configure: what a fault campaign
// reuses a golden twin's prefix by.
#include <gtest/gtest.h>
#include <unistd.h>

#include "fork_helpers.hpp"
#include "hil/run/runner.hpp"

namespace {

using hil::test::expect_no_node_left;
using hil::test::expect_same_data_files;
using hil::test::scratch;

hil::harness::Scenario scenario(const std::vector<std::string>& faults = {}) { return hil::test::fork_scenario(faults); }

hil::harness::RunOptions options(hil::transport::Kind transport, const std::filesystem::path& dir,
                                 std::optional<int64_t> fork_at_ns) {
  auto o = hil::test::fork_run_options(dir, transport);
  o.fork_nodes_at_ns = fork_at_ns;
  return o;
}

nlohmann::json run(const hil::harness::Scenario& s, const hil::harness::RunOptions& o) {
  return hil::harness::run_scenario(s, o).summary;
}

class ForkRun : public ::testing::TestWithParam<hil::transport::Kind> {};

TEST_P(ForkRun, AForkedRunWritesTheUnforkedRunsFilesByteForByte) {
  const auto plain = scratch("fork-plain-" + std::string(hil::transport::to_string(GetParam())));
  const auto forked = scratch("fork-forked-" + std::string(hil::transport::to_string(GetParam())));
  const auto s = scenario();
  const auto plain_summary = run(s, options(hil::transport::Kind::ipc, plain, std::nullopt));
  const auto forked_summary = run(s, options(GetParam(), forked, 1'000'000'000));
  ASSERT_EQ(forked_summary["status"], "ok") << forked_summary.dump(1);
  expect_same_data_files(plain, forked);
  EXPECT_EQ(forked_summary["device_time_s"], plain_summary["device_time_s"]);
  EXPECT_EQ(forked_summary["radio"], plain_summary["radio"]);
  EXPECT_EQ(forked_summary["pose"]["angle_error"], plain_summary["pose"]["angle_error"]);
  EXPECT_EQ(forked_summary["pose"]["displacement_error"], plain_summary["pose"]["displacement_error"]);
  // The links count the parents' frames and the clones': the Fork and Forked, the clone's Hello, HelloAck
  // and Ready, and the parent's Stop and Stopped are the fork's.
  EXPECT_EQ(forked_summary["links"]["device"]["frames_sent"].get<uint64_t>(),
            plain_summary["links"]["device"]["frames_sent"].get<uint64_t>() + 3);
  expect_no_node_left();
}

INSTANTIATE_TEST_SUITE_P(Transports, ForkRun, ::testing::Values(hil::transport::Kind::ipc, hil::transport::Kind::tcp),
                         [](const auto& info) { return std::string(hil::transport::to_string(info.param)); });

TEST(ForkRunFaults, FaultsGivenWithTheForkActAsTheSameFaultsGivenWithConfigure) {
  // One fault of each node that applies faults, all after the fork at 0.75 s (the quantum is 0.25 s): a sensor's offset step
  // (device), a stuck SAR bit (the device's RTL), a RAM bit flip, the MCU's clock off and a brown-out
  // (firmware; its power-on RAM comes from the executable, not from the state at the fork).
  const std::vector<std::string> faults = {
      "kind=sensor_offset_step,target=gyro_z,start_s=0.9,value=0.3",
      "kind=adc_sar_bit_stuck_1,target=adc,start_s=1.1,duration_s=0.2,bit=3",
      "kind=ram_bit_flip,target=scan_ring,start_s=1.25,offset=3,bit=2",
      "kind=oscillator_drift,target=mcu,start_s=1.35,duration_s=0.3,value=3000",
      "kind=brown_out,target=mcu,start_s=1.5,duration_s=0.05",
  };
  const auto s = scenario(faults);
  const auto configured = scratch("fork-faults-configured"), forked = scratch("fork-faults-forked");
  const auto a = run(s, options(hil::transport::Kind::ipc, configured, std::nullopt));
  const auto b = run(s, options(hil::transport::Kind::ipc, forked, 750'000'000));
  ASSERT_EQ(a["status"], "ok") << a.dump(1);
  ASSERT_EQ(b["status"], "ok") << b.dump(1);
  expect_same_data_files(configured, forked);
  EXPECT_EQ(a["faults"], b["faults"]);
  EXPECT_EQ(a["firmware_resets"], b["firmware_resets"]);
  expect_no_node_left();
}

TEST(ForkRunFaults, ANodeCrashGivenWithTheForkFailsTheRunAsFromConfigure) {
  auto s = scenario();
  const auto configured = scratch("fork-crash-configured");
  auto o = options(hil::transport::Kind::ipc, configured, std::nullopt);
  o.faults.push_back(hil::harness::parse_node_fault("device:crash@1.45"));
  std::string configured_error, forked_error;
  try {
    run(s, o);
  } catch (const hil::harness::NodeFailure& e) {
    configured_error = hil::harness::without_node_pid(e.what());
  }
  o.out_dir = scratch("fork-crash-forked");
  o.fork_nodes_at_ns = 1'000'000'000;
  try {
    run(s, o);
  } catch (const hil::harness::NodeFailure& e) {
    forked_error = hil::harness::without_node_pid(e.what());
  }
  ASSERT_FALSE(configured_error.empty());
  EXPECT_EQ(forked_error, configured_error);
  // Up to the crash: summary.json and the data files are written for a failed run too.
  expect_same_data_files(configured, o.out_dir);
  expect_no_node_left();
}

TEST(ForkRunBadInput, AForkThatCannotBeIsRefusedBeforeAnythingIsWritten) {
  const auto dir = scratch("fork-refused");
  auto expect_refused = [&](const hil::harness::Scenario& s, hil::harness::RunOptions o, const std::string& words) {
    try {
      run(s, o);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const hil::harness::UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir));
  };
  expect_refused(scenario(), options(hil::transport::Kind::ipc, dir, 50'000'000), "multiple of the quantum");
  expect_refused(scenario(), options(hil::transport::Kind::ipc, dir, 2'000'000'000), "inside the run");
  expect_refused(scenario(), options(hil::transport::Kind::inproc, dir, 1'000'000'000), "in-process nodes cannot fork");
  expect_refused(scenario({"kind=sensor_offset_step,target=gyro_z,start_s=1.0,value=0.3"}),
                 options(hil::transport::Kind::ipc, dir, 1'000'000'000), "not after the fork");
  auto crash_before = options(hil::transport::Kind::ipc, dir, 1'000'000'000);
  crash_before.faults.push_back(hil::harness::parse_node_fault("rig:crash@0.5"));
  expect_refused(scenario(), crash_before, "the rig node's fault starts at 0.500000 s");
}

}  // namespace
