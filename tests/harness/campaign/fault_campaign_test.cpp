// Fault campaigns as a user runs them (docs/fault-injection.md, "Campaigns"): the shipped short spec gives
// the same outcomes with one and two workers and on inproc and ipc, one golden twin per seed, a report
// with the matrix, the coverage and the JUnit cases, trials that rerun alone from their printed command,
// resume and merge; bad fault spaces exit 2 naming the file, the line and the field.
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "../run_helpers.hpp"

namespace hil::test {
namespace {

const std::string kScenarios = std::string(HIL_SOURCE_DIR) + "/scenarios";
const std::string kSpec = kScenarios + "/campaigns/faults_short.yaml";

std::map<size_t, nlohmann::json> results_by_trial(const std::filesystem::path& dir) {
  std::map<size_t, nlohmann::json> by_trial;
  std::ifstream in(dir / "results.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) {
      const auto j = nlohmann::json::parse(line);
      by_trial[j.at("trial").get<size_t>()] = j;
    }
  }
  return by_trial;
}

// The -j2 run of the shipped short spec, shared by the tests below.
const std::filesystem::path& two_workers() {
  static const std::filesystem::path dir = [] {
    const auto d = scratch("faults-j2");
    const auto r = hil_command("campaign " + kSpec + " --out " + d.string() + " -j2", d);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
    EXPECT_NE(r.out.find("coverage"), std::string::npos) << r.out;
    return d;
  }();
  return dir;
}

TEST(FaultCampaign, EveryTrialHasAnOutcomeAgainstOneTwinPerSeed) {
  const auto& dir = two_workers();
  const auto results = results_by_trial(dir);
  ASSERT_EQ(results.size(), 24u);
  std::set<std::string> twins;
  std::set<uint64_t> seeds;
  for (const auto& [k, r] : results) {
    EXPECT_EQ(r["status"], "ok") << r.dump();
    EXPECT_FALSE(r["outcome"]["class"].get<std::string>().empty());
    EXPECT_TRUE(r["fault"].get<std::string>().starts_with("kind=radio_")) << r["fault"];
    EXPECT_NE(r["reproduce"].get<std::string>().find("--fault '"), std::string::npos);
    twins.insert(r["twin"].get<std::string>());
    seeds.insert(r["seed"].get<uint64_t>());
  }
  EXPECT_EQ(seeds.size(), 2u) << "faults.seeds: 2";
  EXPECT_EQ(twins.size(), 2u);
  size_t twin_folders = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "twins")) twin_folders += e.is_directory() ? 1 : 0;
  EXPECT_EQ(twin_folders, 2u) << "one golden twin per seed";
  EXPECT_FALSE(std::filesystem::exists(dir / "trials-scratch")) << "the trials' own folders are removed";
}

TEST(FaultCampaign, TheReportHasTheMatrixTheCoverageAndTheCriteria) {
  const auto& dir = two_workers();
  const auto s = summary(dir);
  size_t counted = 0;
  for (const auto& [kind, o] : s["outcomes"].items()) {
    size_t in_kind = 0;
    for (const auto& [cls, n] : o["counts"].items()) in_kind += n.get<size_t>();
    EXPECT_EQ(in_kind, o["trials"].get<size_t>()) << kind;
    counted += in_kind;
    const auto& c = s["coverage"][kind];
    if (c["coverage"].is_number()) {
      EXPECT_LE(c["wilson95_low"].get<double>(), c["coverage"].get<double>());
      EXPECT_GE(c["wilson95_high"].get<double>(), c["coverage"].get<double>());
    }
  }
  EXPECT_EQ(counted, 24u);
  const std::string junit = read_file(dir / "junit.xml");
  EXPECT_NE(junit.find("coverage at least 0.9"), std::string::npos) << junit;
  EXPECT_NE(junit.find("SDC at most 0"), std::string::npos) << junit;
  const std::string report = read_file(dir / "report.md");
  EXPECT_NE(report.find("## Outcomes"), std::string::npos);
  EXPECT_NE(report.find("## Diagnostic coverage"), std::string::npos);
  EXPECT_NE(report.find("## Silent data corruption"), std::string::npos);
  for (const auto& t : s["sdc_trials"]) EXPECT_NE(report.find(t["reproduce"].get<std::string>()), std::string::npos);
  EXPECT_EQ(line_count(dir / "trials.csv"), 25u);
}

TEST(FaultCampaign, OneWorkerGivesTheSameOutcomesAsTwo) {
  const auto d = scratch("faults-j1");
  const auto r = hil_command("campaign " + kSpec + " --out " + d.string() + " -j1", d);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  EXPECT_EQ(results_by_trial(d), results_by_trial(two_workers()));
  EXPECT_EQ(read_file(d / "trials.csv"), read_file(two_workers() / "trials.csv"));
}

// Every trial with a golden twin of its own (the sharing benchmark's baseline): the same result lines, and
// no twins folder.
TEST(FaultCampaign, ATwinPerTrialGivesTheSameResultsAsSharedTwins) {
  const auto d = scratch("faults-twin-per-trial");
  const auto r = hil_command("campaign " + kSpec + " --out " + d.string() + " -j2 --twin-per-trial", d);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  EXPECT_EQ(results_by_trial(d), results_by_trial(two_workers()));
  EXPECT_FALSE(std::filesystem::exists(d / "twins"));
  EXPECT_FALSE(std::filesystem::exists(d / "trials-scratch"));
}

// The short spec over ipc (every node in its own process), written into `d`.
std::filesystem::path ipc_spec(const std::filesystem::path& d) {
  std::filesystem::create_directories(d);
  std::string spec = read_file(kSpec);
  spec.replace(spec.find("transport: inproc"), 17, "transport: ipc");
  spec.replace(spec.find("../rotation_60deg_1hz.yaml"), 26, kScenarios + "/rotation_60deg_1hz.yaml");
  const auto file = d / "faults_short_ipc.yaml";
  std::ofstream(file) << spec;
  return file;
}

// The spec on ipc (the firmware in its own process): the same result lines trial for trial, what each
// fault found where it struck included (a worker runs its inproc trials in one process, one after
// another), but for the transport in the reproduction command.
TEST(FaultCampaign, IpcGivesTheSameResultsAsInproc) {
  const auto d = scratch("faults-ipc");
  const auto r = hil_command("campaign " + ipc_spec(d).string() + " --out " + (d / "out").string() + " -j2", d / "out");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  auto ipc = results_by_trial(d / "out"), inproc = results_by_trial(two_workers());
  ASSERT_EQ(ipc.size(), inproc.size());
  for (auto& [k, a] : inproc) {
    auto& b = ipc.at(k);
    EXPECT_NE(a["reproduce"].get<std::string>().find("--transport inproc"), std::string::npos) << k;
    EXPECT_NE(b["reproduce"].get<std::string>().find("--transport ipc"), std::string::npos) << k;
    a.erase("reproduce");
    b.erase("reproduce");
    EXPECT_EQ(b, a) << k;
  }
}

// Node processes cloned by the workers' fork servers against executed anew: the same result lines, and
// the node crashes of the spec still classed by their signal.
// Node crashes, RAM flips and SAR bits, 8 trials of 1 s on `transport`, written into `d`.
std::filesystem::path nodes_spec(const std::filesystem::path& d, const std::string& transport) {
  std::filesystem::create_directories(d);
  const auto spec = d / ("faults_nodes_" + transport + ".yaml");
  std::ofstream(spec) << "name: faults_nodes\ntitle: nodes, RAM and ADC faults\nseed: 7\ntrials: 8\n"
                         "duration_s: 1.0\ntransport: " + transport + "\nnode_timeout_s: 2\n"
                         "rows:\n  - name: rotation\n    scenario: " + kScenarios + "/rotation_60deg_1hz.yaml\n"
                         "faults:\n  seeds: 2\n  draw:\n"
                         "    - {kind: node_crash, weight: 2, target: [rig, device, firmware], start_s: {uniform: [0.3, 0.8]}}\n"
                         "    - {kind: ram_bit_flip, target: scan_ring, start_s: {uniform: [0.3, 0.8]}, offset: random, bit: {range: [0, 7]}}\n"
                         "    - {kind: adc_sar_bit_stuck_1, target: adc, bit: {range: [0, 11]}, start_s: {uniform: [0.3, 0.8]}}\n";
  return spec;
}

TEST(FaultCampaign, NodesFromForkServersGiveTheSameResultsAsExecutedNodes) {
  const auto d = scratch("faults-fork-servers");
  const auto spec = nodes_spec(d, "ipc");
  const auto cloned = hil_command("campaign " + spec.string() + " --out " + (d / "cloned").string() + " -j2", d / "cloned");
  ASSERT_TRUE(cloned.exit_code == 0 || cloned.exit_code == 1) << cloned.err;
  const auto executed =
      hil_command("campaign " + spec.string() + " --out " + (d / "executed").string() + " -j2 --exec-nodes", d / "executed");
  ASSERT_TRUE(executed.exit_code == 0 || executed.exit_code == 1) << executed.err;
  const auto a = results_by_trial(d / "cloned"), b = results_by_trial(d / "executed");
  ASSERT_EQ(a.size(), b.size());
  size_t crashes = 0;
  for (const auto& [k, r] : a) {
    EXPECT_EQ(r, b.at(k)) << "trial " << k;
    crashes += r["outcome"]["class"] == "crash" ? 1 : 0;
  }
  EXPECT_GT(crashes, 0u) << "the spec should hold a node crash, to show one is seen in a cloned node";
}

// A row whose own scenario crashes a node: in an inproc campaign its trials run over ipc too, the node
// named in the outcome (not the worker), with the result lines of the same spec over ipc.
TEST(FaultCampaign, ARowThatCrashesANodeRunsOverIpcInAnInprocCampaign) {
  const auto d = scratch("faults-row-crash");
  std::filesystem::create_directories(d);
  std::ofstream(d / "rotation_rig_crash.yaml") << read_file(kScenarios + "/rotation_60deg_1hz.yaml")
                                               << "\nfaults:\n  - {kind: node_crash, target: rig, start_s: 0.9}\n";
  auto spec_on = [&](const std::string& transport) {
    const auto spec = d / ("row_crash_" + transport + ".yaml");
    std::ofstream(spec) << "name: row_crash\ntitle: a row that crashes the rig\nseed: 3\ntrials: 2\nduration_s: 1.0\n"
                           "transport: " + transport + "\nnode_timeout_s: 2\n"
                           "rows:\n  - name: rotation\n    scenario: " + (d / "rotation_rig_crash.yaml").string() + "\n"
                           "faults:\n  seeds: 1\n  draw:\n"
                           "    - {kind: sensor_offset_step, target: gyro_z, start_s: {uniform: [0.2, 0.5]}, value: 0.3}\n";
    return spec;
  };
  const auto in_one = hil_command("campaign " + spec_on("inproc").string() + " --out " + (d / "inproc").string(), d / "inproc");
  ASSERT_TRUE(in_one.exit_code == 0 || in_one.exit_code == 1) << in_one.err;
  const auto over_ipc = hil_command("campaign " + spec_on("ipc").string() + " --out " + (d / "ipc").string(), d / "ipc");
  ASSERT_TRUE(over_ipc.exit_code == 0 || over_ipc.exit_code == 1) << over_ipc.err;
  auto a = results_by_trial(d / "inproc"), b = results_by_trial(d / "ipc");
  ASSERT_EQ(a.size(), 2u);
  for (auto& [k, r] : a) {
    EXPECT_NE(r["reproduce"].get<std::string>().find("--transport ipc"), std::string::npos) << r;
    EXPECT_NE(r["outcome"]["reason"].get<std::string>().find("a node died: node 'rig'"), std::string::npos) << r;
    r.erase("reproduce");
    b.at(k).erase("reproduce");
    EXPECT_EQ(r, b.at(k)) << "trial " << k;
  }
}

// An inproc campaign runs its node-crash trials over ipc (a crash needs the node in its own process), and
// says so in their reproduction commands; every other trial stays in one process. The result lines are
// those of the same spec over ipc.
TEST(FaultCampaign, AnInprocCampaignRunsItsNodeCrashesOverIpcWithTheSameResults) {
  const auto d = scratch("faults-inproc-crashes");
  const auto in_one = hil_command("campaign " + nodes_spec(d, "inproc").string() + " --out " + (d / "inproc").string() + " -j2",
                                  d / "inproc");
  ASSERT_TRUE(in_one.exit_code == 0 || in_one.exit_code == 1) << in_one.err;
  const auto over_ipc = hil_command("campaign " + nodes_spec(d, "ipc").string() + " --out " + (d / "ipc").string() + " -j2",
                                    d / "ipc");
  ASSERT_TRUE(over_ipc.exit_code == 0 || over_ipc.exit_code == 1) << over_ipc.err;
  auto a = results_by_trial(d / "inproc"), b = results_by_trial(d / "ipc");
  ASSERT_EQ(a.size(), b.size());
  size_t crashes = 0;
  for (auto& [k, r] : a) {
    const bool crash = r["fault_kind"] == "node_crash";
    crashes += crash ? 1 : 0;
    const std::string command = r["reproduce"];
    EXPECT_NE(command.find(crash ? "--transport ipc" : "--transport inproc"), std::string::npos) << command;
    r.erase("reproduce");
    b.at(k).erase("reproduce");
    EXPECT_EQ(r, b.at(k)) << "trial " << k;
    if (crash) EXPECT_NE(r["outcome"]["reason"].get<std::string>().find("a node died"), std::string::npos) << r;
  }
  EXPECT_GT(crashes, 0u) << "the spec should hold a node crash";
}

// Prefix reuse (docs/fault-injection.md, "Prefix reuse"): the trials of a golden twin branch from one run
// of it at their faults, over every kind of the shipped spec. The same result lines as trials run from
// t = 0, with two workers and with one, and every trial that can branch did.
TEST(FaultCampaign, PrefixReuseGivesTheSameResultsAsTrialsFromTheStart) {
  const auto d = scratch("faults-prefix-reuse");
  std::filesystem::create_directories(d);
  std::string spec = read_file(kScenarios + "/campaigns/faults_all_kinds.yaml");
  spec.replace(spec.find("trials: 1000"), 12, "trials: 30");
  spec.replace(spec.find("seeds: 10"), 9, "seeds: 2");
  spec.replace(spec.find("../rotation_60deg_1hz_battery.yaml"), 34, kScenarios + "/rotation_60deg_1hz_battery.yaml");
  const auto file = d / "faults_all_kinds_30.yaml";
  std::ofstream(file) << spec;
  auto campaign = [&](const std::string& name, const std::string& flags) {
    const auto out = d / name;
    const auto r = hil_command("campaign " + file.string() + " --out " + out.string() + " " + flags, out);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
    return out;
  };
  const auto whole = results_by_trial(campaign("whole", "-j2"));
  const auto reuse_dir = campaign("reuse-j2", "-j2 --prefix-reuse");
  ASSERT_EQ(whole.size(), 30u);
  EXPECT_EQ(results_by_trial(reuse_dir), whole);
  EXPECT_EQ(results_by_trial(campaign("reuse-j1", "-j1 --prefix-reuse")), whole);
  // Every trial branches but those with a radio fault (the channel takes its faults before its first
  // byte) and those whose fault starts within the first quantum (0.25 s).
  size_t can_branch = 0;
  for (const auto& [k, r] : whole) {
    const bool radio = r["fault_kind"].get<std::string>().rfind("radio_", 0) == 0;
    can_branch += !radio && r["outcome"]["fault_start_s"].get<double>() > 0.25 ? 1 : 0;
  }
  const auto summary = nlohmann::json::parse(read_file(reuse_dir / "summary.json"));
  EXPECT_GT(can_branch, 20u);
  EXPECT_EQ(summary["timing"]["prefix_reuse"]["trials_branched"], can_branch) << summary["timing"].dump();
  EXPECT_FALSE(std::filesystem::exists(reuse_dir / "trials-scratch"));
}

TEST(FaultCampaign, ATrialRerunsAloneFromItsCommandWithTheSameOutcome) {
  const auto results = results_by_trial(two_workers());
  // One trial of each class the campaign found.
  std::map<std::string, nlohmann::json> by_class;
  for (const auto& [k, r] : results) by_class.emplace(r["outcome"]["class"].get<std::string>(), r);
  for (const auto& [cls, r] : by_class) {
    std::string command = r["reproduce"].get<std::string>();
    ASSERT_TRUE(command.starts_with("hil run ")) << command;
    const auto d = scratch("faults-rerun-" + cls);
    const auto twin_at = command.find("--twin runs/");
    ASSERT_NE(twin_at, std::string::npos) << command;
    command = command.substr(4, twin_at - 4) + "--twin " + (d / "twin").string();
    const auto rerun = hil_command(command + " --quiet --out " + (d / "run").string(), d / "run");
    ASSERT_EQ(rerun.exit_code, 0) << command << "\n" << rerun.err;
    auto mine = summary(d / "run")["outcome"];
    auto theirs = r["outcome"];
    for (auto* o : {&mine, &theirs}) {
      o->erase("twin");
      o->erase("twin_seed");
    }
    EXPECT_EQ(mine, theirs) << command;
  }
}

TEST(FaultCampaign, ShardsMergedAndAResumeEqualTheUnshardedRun) {
  const auto a = scratch("faults-shard0"), b = scratch("faults-shard1"), merged = scratch("faults-merged");
  ASSERT_LE(hil_command("campaign " + kSpec + " --out " + a.string() + " --shard 0/2 -j2", a).exit_code, 1);
  ASSERT_LE(hil_command("campaign " + kSpec + " --out " + b.string() + " --shard 1/2 -j2", b).exit_code, 1);
  const auto m = hil_command("merge " + kSpec + " " + a.string() + " " + b.string() + " --out " + merged.string(), merged);
  ASSERT_LE(m.exit_code, 1) << m.err;
  EXPECT_EQ(read_file(merged / "trials.csv"), read_file(two_workers() / "trials.csv"));
  EXPECT_EQ(summary(merged)["outcomes"], summary(two_workers())["outcomes"]);
  // A resume of a complete folder runs nothing and reports the same.
  const auto again = hil_command("campaign " + kSpec + " --out " + a.string() + " --shard 0/2 --resume", a);
  ASSERT_LE(again.exit_code, 1) << again.err;
  EXPECT_NE(again.err.find("12 of 12 trials already done"), std::string::npos) << again.err;
}

// Writes a fault campaign spec whose faults: section is `faults` and expects exit 2 with "FILE:LINE:
// FIELD" in the message.
void expect_spec_refused(const std::string& name, const std::string& faults, const std::string& expected) {
  const auto d = scratch("faults-bad-" + name);
  std::filesystem::create_directories(d);
  const auto file = d / "spec.yaml";
  std::ofstream(file) << "name: bad\nseed: 1\ntrials: 4\nduration_s: 1.0\nrows:\n  - name: r\n    scenario: " << kScenarios
                      << "/rotation_60deg_1hz.yaml\n" << faults;
  const auto r = hil_command("campaign " + file.string() + " --out " + (d / "out").string(), d / "out");
  EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
  EXPECT_NE(r.err.find(file.string() + ":" + expected), std::string::npos) << name << ": " << r.err;
  EXPECT_FALSE(std::filesystem::exists(d / "out")) << "nothing is written for bad input";
}

TEST(FaultCampaign, BadFaultSpacesExitTwoNamingFileLineAndField) {
  expect_spec_refused("unknown-kind", "faults:\n  draw:\n    - kind: cosmic_ray\n      target: adc\n      start_s: 0.5\n",
                      "10: faults.draw[0].kind");
  expect_spec_refused("bad-distribution",
                      "faults:\n  draw:\n    - kind: radio_fade\n      target: uplink\n      start_s: {uniform: [0.8, 0.2]}\n",
                      "12: faults.draw[0].start_s");
  expect_spec_refused("unknown-distribution",
                      "faults:\n  draw:\n    - kind: radio_fade\n      target: uplink\n      start_s: {normal: [0.5, 0.1]}\n",
                      "12: faults.draw[0].start_s");
  expect_spec_refused("log-uniform-at-zero",
                      "faults:\n  draw:\n    - kind: radio_fade\n      target: uplink\n      start_s: 0.5\n"
                      "      duration_s: {log_uniform: [0, 0.1]}\n",
                      "13: faults.draw[0].duration_s");
  expect_spec_refused("bad-target",
                      "faults:\n  draw:\n    - kind: radio_fade\n      target: [uplink, sideways]\n      start_s: 0.5\n",
                      "11: faults.draw[0].target");
  expect_spec_refused("bad-fixed-target",
                      "faults:\n  draw:\n    - kind: radio_fade\n      target: sideways\n      start_s: 0.5\n",
                      "11: faults.draw[0].target: the fault kind=radio_fade,target=sideways,start_s=0.5 is refused: target: ");
  expect_spec_refused("past-the-end",
                      "faults:\n  draw:\n    - kind: radio_fade\n      target: uplink\n      start_s: {uniform: [0.5, 3.0]}\n",
                      "12: faults.draw[0].start_s");
  expect_spec_refused("node-timeout-too-short",
                      "node_timeout_s: 0.01\nfaults:\n  draw:\n    - {kind: radio_fade, target: uplink, start_s: 0.5}\n",
                      "8: node_timeout_s");
  expect_spec_refused("battery-not-measured",
                      "faults:\n  draw:\n    - {kind: battery_sag, target: mcu, start_s: 0.5, value: 0.5}\n",
                      "10: faults.draw[0].kind");
  expect_spec_refused("unknown-field",
                      "faults:\n  draw:\n    - kind: radio_fade\n      target: uplink\n      start_s: 0.5\n      colour: red\n",
                      "13: faults.draw[0].colour");
  expect_spec_refused("both-lists",
                      "faults:\n  draw:\n    - {kind: radio_fade, target: uplink, start_s: 0.5}\n"
                      "  exhaustive:\n    - {kind: radio_fade, target: uplink, start_s: 0.5}\n",
                      "10: faults.draw");
  expect_spec_refused("exhaustive-uniform",
                      "faults:\n  exhaustive:\n    - kind: radio_fade\n      target: uplink\n      start_s: {uniform: [0.2, 0.5]}\n",
                      "12: faults.exhaustive[0].start_s");
  expect_spec_refused("criterion-without-kind",
                      "faults:\n  draw:\n    - {kind: radio_fade, target: uplink, start_s: 0.5}\n"
                      "pass:\n  - {kinds: \"adc_*\", coverage_at_least: 0.9}\n",
                      "12: pass[0].kinds");
}

TEST(FaultCampaign, AnExhaustiveListRunsEveryCombinationOnEverySeed) {
  const auto d = scratch("faults-exhaustive");
  std::filesystem::create_directories(d);
  const auto file = d / "spec.yaml";
  std::ofstream(file) << "name: exhaustive\nseed: 3\nduration_s: 1.0\nrows:\n  - name: r\n    scenario: " << kScenarios
                      << "/rotation_60deg_1hz.yaml\nfaults:\n  seeds: 1\n  exhaustive:\n"
                         "    - kind: radio_fade\n      target: uplink\n      start_s: [0.3, 0.6]\n      duration_s: [0.05, 0.2]\n";
  const auto r = hil_command("campaign " + file.string() + " --out " + (d / "out").string() + " -j2", d / "out");
  ASSERT_LE(r.exit_code, 1) << r.err;
  const auto results = results_by_trial(d / "out");
  ASSERT_EQ(results.size(), 4u);
  std::set<std::string> faults;
  for (const auto& [k, res] : results) faults.insert(res["fault"].get<std::string>());
  EXPECT_EQ(faults.size(), 4u) << "every combination once";
}

}  // namespace
}  // namespace hil::test
