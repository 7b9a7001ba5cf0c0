// Branching a run (run_branches, docs/fault-injection.md "Prefix reuse"): a faultless run forks the
// harness and every node at each branch's quantum, and the copies go on as the branch's own run from
// t = 0 would have, to the same bits; the run waits for each branch's end and hears its report.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "fork_helpers.hpp"
#include "hil/run/runner.hpp"

namespace {

using hil::test::expect_no_node_left;
using hil::test::expect_same_data_files;
using hil::test::read_file;
using hil::test::scratch;

hil::harness::Scenario scenario(const std::vector<std::string>& faults = {}) { return hil::test::fork_scenario(faults); }

hil::harness::RunOptions options(const std::filesystem::path& dir, hil::transport::Kind transport = hil::transport::Kind::ipc) {
  return hil::test::fork_run_options(dir, transport);
}

nlohmann::json summary_of(const std::filesystem::path& dir) { return nlohmann::json::parse(read_file(dir / "summary.json")); }

// A branch for `faults` (and `node_fault`) at its latest branch point, reporting its summary's status.
hil::harness::RunBranch branch(const std::string& name, const std::vector<std::string>& faults, const std::string& node_fault = "") {
  hil::harness::RunBranch b;
  b.scenario = scenario(faults);
  const auto dir = scratch("branch-" + name);
  b.options = options(dir);
  if (!node_fault.empty()) b.options.faults.push_back(hil::harness::parse_node_fault(node_fault));
  b.t_ns = *hil::harness::branch_point_ns(b.scenario, b.options);
  b.report = [dir] { return summary_of(dir).value("status", "none") + " in " + std::to_string(::getpid()); };
  return b;
}

TEST(BranchRun, EveryBranchWritesItsPlainRunsFilesByteForByte) {
  hil::harness::BranchPlan plan;
  // Faults of the device, its RTL, the firmware's RAM and clock and its supply, and a node crash; their
  // branch points 0.75, 1.0 and 1.25 s (the quantum is 0.25 s), two of them shared.
  plan.branches.push_back(branch("offset", {"kind=sensor_offset_step,target=gyro_z,start_s=0.9,value=0.3"}));
  plan.branches.push_back(branch("sar-bit", {"kind=adc_sar_bit_stuck_1,target=adc,start_s=1.1,duration_s=0.2,bit=3"}));
  plan.branches.push_back(branch("ram", {"kind=ram_bit_flip,target=scan_ring,start_s=1.25,offset=3,bit=2",
                                         "kind=oscillator_drift,target=mcu,start_s=1.35,duration_s=0.3,value=3000"}));
  plan.branches.push_back(branch("brown-out", {"kind=brown_out,target=mcu,start_s=1.5,duration_s=0.05"}));
  plan.branches.push_back(branch("crash", {}, "device:crash@1.45"));
  EXPECT_EQ(plan.branches[0].t_ns, 750'000'000);
  EXPECT_EQ(plan.branches[1].t_ns, 1'000'000'000);
  EXPECT_EQ(plan.branches[2].t_ns, 1'000'000'000);
  EXPECT_EQ(plan.branches[3].t_ns, 1'250'000'000);
  EXPECT_EQ(plan.branches[4].t_ns, 1'250'000'000);
  std::vector<std::string> reports(plan.branches.size());
  std::vector<size_t> order;
  plan.on_branch_end = [&](size_t index, const hil::harness::BranchEnd& end) {
    order.push_back(index);
    EXPECT_TRUE(end.report) << "branch " << index << ": " << end.failure;
    if (end.report) reports[index] = *end.report;
  };
  const auto shared = scratch("branch-shared");
  hil::harness::run_branches(scenario(), options(shared), plan);
  EXPECT_EQ(order, (std::vector<size_t>{0, 1, 2, 3, 4}));
  EXPECT_FALSE(std::filesystem::exists(shared)) << "the forking run's folder is its own and removed";
  for (size_t i = 0; i < plan.branches.size(); ++i) {
    const auto& b = plan.branches[i];
    const bool crash = i == 4;
    EXPECT_EQ(reports[i].rfind(crash ? "failed in " : "ok in ", 0), 0u) << reports[i];
    EXPECT_NE(reports[i].find(" in " + std::to_string(::getpid())), 0u) << "reported from the branch's own process";
    auto plain = b.options;
    plain.out_dir = scratch("branch-plain-" + std::to_string(i));
    std::string plain_error;
    try {
      hil::harness::run_scenario(b.scenario, plain);
    } catch (const hil::harness::NodeFailure& e) {
      plain_error = hil::harness::without_node_pid(e.what());
    }
    EXPECT_EQ(plain_error.empty(), !crash);
    expect_same_data_files(plain.out_dir, b.options.out_dir);
    const auto a = summary_of(plain.out_dir), c = summary_of(b.options.out_dir);
    for (const char* key : {"status", "faults", "firmware_resets", "radio", "device", "device_time_s", "seed"}) {
      EXPECT_EQ(a.value(key, nlohmann::json()), c.value(key, nlohmann::json())) << "branch " << i << ": " << key;
    }
    if (crash) EXPECT_EQ(hil::harness::without_node_pid(c["error"]["what"]), plain_error);
    // Its figures are its own, from its branch point: none counts the shared run's prefix.
    EXPECT_FALSE(a.contains("branched_at_s"));
    EXPECT_EQ(c.value("branched_at_s", -1.0), static_cast<double>(b.t_ns) * 1e-9) << "branch " << i;
    EXPECT_GE(c["phases"]["loop_cpu_s"].get<double>(), 0.0) << "branch " << i;
    EXPECT_LE(c["phases"]["total_cpu_s"].get<double>(), a["phases"]["total_cpu_s"].get<double>() + 0.5) << "branch " << i;
    EXPECT_GT(c["phases"]["total_cpu_s"].get<double>(), 0.0) << "branch " << i;
  }
  expect_no_node_left();
}

TEST(BranchRun, ABranchThatFailsOrOverrunsIsReportedAndTheOthersStillRun) {
  hil::harness::BranchPlan plan;
  plan.branches.push_back(branch("aborts", {"kind=sensor_offset_step,target=gyro_z,start_s=0.9,value=0.3"}));
  plan.branches.push_back(branch("throws", {"kind=sensor_offset_step,target=gyro_x,start_s=0.9,value=0.3"}));
  plan.branches.push_back(branch("overruns", {"kind=sensor_offset_step,target=gyro_y,start_s=1.2,value=0.3"}));
  plan.branches.push_back(branch("fine", {"kind=sensor_offset_step,target=acc_x,start_s=1.6,value=0.3"}));
  plan.branches[0].report = []() -> std::string { std::abort(); };
  plan.branches[1].report = []() -> std::string { throw std::runtime_error("cannot classify"); };
  plan.branches[2].report = [] {
    std::this_thread::sleep_for(std::chrono::seconds(30));
    return std::string("late");
  };
  plan.branch_wall_limit_s = 3;
  std::vector<hil::harness::BranchEnd> ends(plan.branches.size());
  plan.on_branch_end = [&](size_t index, const hil::harness::BranchEnd& end) { ends[index] = end; };
  const auto started = std::chrono::steady_clock::now();
  hil::harness::run_branches(scenario(), options(scratch("branch-failing-shared")), plan);
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(25)) << "the overrunning branch was killed";
  EXPECT_FALSE(ends[0].report);
  EXPECT_NE(ends[0].failure.find("killed by signal 6"), std::string::npos) << ends[0].failure;
  EXPECT_NE(ends[0].failure.find("before it reported"), std::string::npos) << ends[0].failure;
  EXPECT_FALSE(ends[1].report);
  EXPECT_EQ(ends[1].failure, "the branch's report failed: cannot classify");
  EXPECT_FALSE(ends[2].report);
  EXPECT_NE(ends[2].failure.find("longer than its limit of 3 s"), std::string::npos) << ends[2].failure;
  ASSERT_TRUE(ends[3].report) << ends[3].failure;
  EXPECT_EQ(ends[3].report->rfind("ok in ", 0), 0u);
  expect_no_node_left();
}

TEST(BranchRun, TheBranchPointIsTheLastQuantumBeforeEveryFault) {
  const auto dir = scratch("branch-point");
  auto point = [&](const std::vector<std::string>& faults, hil::transport::Kind transport = hil::transport::Kind::ipc) {
    return hil::harness::branch_point_ns(scenario(faults), options(dir, transport));
  };
  EXPECT_EQ(point({"kind=sensor_offset_step,target=gyro_z,start_s=0.9,value=0.3"}), 750'000'000);
  EXPECT_EQ(point({"kind=sensor_offset_step,target=gyro_z,start_s=1.0,value=0.3"}), 750'000'000) << "strictly before";
  EXPECT_EQ(point({"kind=sensor_offset_step,target=gyro_z,start_s=1.8,value=0.3",
                   "kind=brown_out,target=mcu,start_s=0.6,duration_s=0.05"}),
            500'000'000)
      << "before the earliest";
  EXPECT_FALSE(point({})) << "nothing to branch for";
  EXPECT_FALSE(point({"kind=sensor_offset_step,target=gyro_z,start_s=0.2,value=0.3"})) << "within the first quantum";
  EXPECT_FALSE(point({"kind=radio_bit_errors,target=uplink,start_s=1.2,duration_s=0.2,value=0.001"})) << "a radio fault";
  EXPECT_FALSE(point({"kind=sensor_offset_step,target=gyro_z,start_s=0.9,value=0.3"}, hil::transport::Kind::tcp));
  EXPECT_FALSE(point({"kind=sensor_offset_step,target=gyro_z,start_s=0.9,value=0.3"}, hil::transport::Kind::inproc));
}

TEST(BranchRun, APlanThatCannotBeKeptToTheBitIsRefused) {
  auto refused = [&](const hil::harness::Scenario& s, const hil::harness::RunOptions& o, hil::harness::BranchPlan plan,
                     const std::string& words) {
    plan.on_branch_end = [](size_t, const hil::harness::BranchEnd&) {};
    try {
      hil::harness::run_branches(s, o, plan);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  };
  const auto dir = scratch("branch-refused");
  hil::harness::BranchPlan one;
  one.branches.push_back(branch("refused", {"kind=sensor_offset_step,target=gyro_z,start_s=0.9,value=0.3"}));
  refused(scenario({"kind=brown_out,target=mcu,start_s=0.6,duration_s=0.05"}), options(dir), one, "faults of its own");
  refused(scenario(), options(""), one, "needs a folder");
  auto late = one;
  late.branches[0].t_ns = 1'000'000'000;
  refused(scenario(), options(dir), late, "not a quantum boundary at or before 0.750000 s");
  auto other_seed = one;
  other_seed.branches[0].scenario.seed = 6;
  refused(scenario(), options(dir), other_seed, "not a branch of this run's scenario");
  auto out_of_order = one;
  out_of_order.branches.push_back(branch("earlier", {"kind=sensor_offset_step,target=gyro_z,start_s=0.6,value=0.3"}));
  refused(scenario(), options(dir), out_of_order, "before the branch ahead of it");
}

}  // namespace
