// `hil campaign` and `hil merge` as a user runs them: determinism across worker counts, resume after a
// kill, shards merged, the folder's integrity (fingerprint, lock, duplicates, disk full), and bad specs.
#include <signal.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../run_helpers.hpp"

namespace hil::test {
namespace {

const std::string kSpec = std::string(HIL_SOURCE_DIR) + "/tests/harness/campaign/data/campaign_small.yaml";

// trial index → its result line (the file's order depends on which worker finished first).
std::map<size_t, nlohmann::json> results_of(const std::filesystem::path& dir) {
  std::map<size_t, nlohmann::json> by_trial;
  std::ifstream in(dir / "results.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(by_trial.emplace(j.at("trial").get<size_t>(), j).second) << "trial repeated: " << line;
  }
  return by_trial;
}

size_t lines_in(const std::filesystem::path& file) {
  std::ifstream in(file);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) n += line.empty() ? 0 : 1;
  return n;
}

std::vector<std::string> lines_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// `hil campaign SPEC --out DIR ARGS...` in a child process that the test can kill; output beside DIR.
pid_t start_campaign(const std::string& spec, const std::filesystem::path& dir, const char* jobs) {
  std::filesystem::create_directories(dir.parent_path());
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string out = dir.string() + ".log";
    ::freopen(out.c_str(), "w", stderr);
    ::freopen(out.c_str(), "w", stdout);
    ::execl((std::string(HIL_BIN_DIR) + "/hil").c_str(), "hil", "campaign", spec.c_str(), "--out", dir.c_str(), jobs,
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Waits until `file` has `n` lines or a minute has passed.
void wait_for_lines(const std::filesystem::path& file, size_t n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (lines_in(file) < n && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// One uninterrupted -j1 run, shared by the tests below as the reference.
const std::filesystem::path& reference() {
  static const std::filesystem::path dir = [] {
    const auto d = scratch("campaign-j1");
    const auto r = hil_command("campaign " + kSpec + " --out " + d.string() + " -j1", d);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  return dir;
}

TEST(Campaign, RunsEveryTrialAndReportsThePaperTable) {
  const auto& dir = reference();
  const auto results = results_of(dir);
  ASSERT_EQ(results.size(), 12u);
  for (const auto& [k, r] : results) {
    EXPECT_EQ(r["status"], "ok") << r.dump();
    EXPECT_EQ(r["row"], k < 6 ? "rotation" : "translation");
    EXPECT_TRUE(r["radio"]["accounted"].get<bool>());
    EXPECT_GT(r["angle_error_deg"].get<double>(), 0);
  }
  EXPECT_NE(results.at(0)["seed"], results.at(1)["seed"]) << "every trial draws its own errors";
  const auto s = summary(dir);
  EXPECT_EQ(s["trials_with_result"], 12);
  EXPECT_EQ(s["rows"][0]["ours"]["me_angle_deg"].get<double>() > 0, true);
  EXPECT_NEAR(s["rows"][0]["ratio"]["me_angle_deg"].get<double>(),
              s["rows"][0]["ours"]["me_angle_deg"].get<double>() / 0.4, 1e-12);
  EXPECT_TRUE(s["rows"][0].contains("growth"));
  for (const char* f : {"report.md", "trials.csv", "junit.xml", "angle_errors_rotation.svg", "growth_rotation.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  EXPECT_NE(read_file(dir / "junit.xml").find("failures=\"0\""), std::string::npos);
}

TEST(Campaign, TwoWorkersGiveTheSameResultsAsOne) {
  const auto dir = scratch("campaign-j2");
  const auto r = hil_command("campaign " + kSpec + " --out " + dir.string() + " -j2", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(results_of(dir), results_of(reference()));
  EXPECT_EQ(read_file(dir / "trials.csv"), read_file(reference() / "trials.csv"));
}

TEST(Campaign, ResumeAfterAKillRepeatsAndLosesNothing) {
  const auto dir = scratch("campaign-killed");
  const pid_t pid = start_campaign(kSpec, dir, "-j2");
  // Kill it (no chance to clean up) once a few trials are on disk.
  wait_for_lines(dir / "results.jsonl", 3);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const size_t before = lines_in(dir / "results.jsonl");
  ASSERT_GE(before, 3u);
  ASSERT_LT(before, 12u) << "the campaign finished before it could be killed: the test proves nothing";
  // Without --resume the folder is refused, with it only the missing trials run.
  EXPECT_EQ(hil_command("campaign " + kSpec + " --out " + dir.string(), dir).exit_code, 2);
  const auto r = hil_command("campaign " + kSpec + " --out " + dir.string() + " -j2 --resume", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming, " + std::to_string(before) + " of 12"), std::string::npos) << r.err;
  EXPECT_EQ(lines_in(dir / "results.jsonl"), 12u);
  EXPECT_EQ(results_of(dir), results_of(reference()));
  // The resume's speed is that of the trials it ran, not of every trial in the folder.
  const auto timing = summary(dir)["timing"];
  ASSERT_EQ(timing["trials_run"].get<size_t>(), 12 - before);
  double device_s = 0;
  for (const auto& [trial, result] : results_of(reference())) device_s += result.value("device_time_s", 0.0);
  EXPECT_NEAR(timing["device_s_per_wall_s_per_job"].get<double>(),
              device_s / 12 * static_cast<double>(12 - before) / timing["wall_s"].get<double>() / 2, 1e-9);
}

TEST(Campaign, TwoShardsMergedEqualOneUnshardedRun) {
  const auto a = scratch("campaign-shard0"), b = scratch("campaign-shard1"), merged = scratch("campaign-merged");
  ASSERT_EQ(hil_command("campaign " + kSpec + " --out " + a.string() + " --shard 0/2", a).exit_code, 0);
  // The second shard's index comes from the environment, as in a Slurm job array.
  ASSERT_EQ(hil_command("campaign " + kSpec + " --out " + b.string(), b, "SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2").exit_code, 0);
  EXPECT_EQ(results_of(a).size(), 6u);
  EXPECT_EQ(results_of(b).size(), 6u);
  EXPECT_EQ(results_of(b).count(1), 1u);
  // A line repeated in a shard (two campaigns in one folder) is kept once and reported.
  std::ofstream(a / "results.jsonl", std::ios::app) << lines_of(a / "results.jsonl").front() << "\n";
  const auto r = hil_command("merge " + kSpec + " " + a.string() + " " + b.string() + " --out " + merged.string(), merged);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 duplicate result line dropped"), std::string::npos) << r.err;
  EXPECT_EQ(lines_in(merged / "results.jsonl"), 12u);
  EXPECT_EQ(results_of(merged), results_of(reference()));
  EXPECT_EQ(read_file(merged / "trials.csv"), read_file(reference() / "trials.csv"));
  EXPECT_EQ(summary(merged)["rows"], summary(reference())["rows"]);
  // A shard of another spec is refused.
  const auto other = scratch("campaign-other-spec");
  std::filesystem::create_directories(other);
  std::ofstream(other / "campaign.json") << "{\"fingerprint\": \"something else\"}";
  EXPECT_EQ(hil_command("merge " + kSpec + " " + a.string() + " " + other.string() + " --out " +
                            scratch("campaign-merged-bad").string(),
                        other)
                .exit_code,
            2);
}

// A campaign of one short trial whose scenario reads its profile, board layout and NVM image from a
// folder of its own, so that a test can edit each of them.
struct OwnInputs {
  std::filesystem::path spec, profile, layout, nvm;
};

OwnInputs campaign_with_own_inputs(const std::string& name) {
  const auto dir = scratch(name);
  std::filesystem::create_directories(dir);
  const std::filesystem::path source = HIL_SOURCE_DIR;
  OwnInputs in{dir / "spec.yaml", dir / "paper.yaml", dir / "board.yaml", dir / "nvm.bin"};
  std::filesystem::copy_file(source / "virtual-device/profiles/paper.yaml", in.profile);
  std::filesystem::copy_file(source / "virtual-device/profiles/board_4x5cm.yaml", in.layout);
  std::ofstream(in.nvm, std::ios::binary) << std::string(256, '\xff');
  std::ofstream(dir / "scenario.yaml") << "name: own\nduration_s: 0.5\nseed: 1\nmotion: {kind: static}\n"
                                          "device: {profile: paper.yaml, board_layout: board.yaml}\n"
                                          "firmware: {nvm: nvm.bin}\n";
  std::ofstream(in.spec) << "name: own\nseed: 3\ntrials: 1\nrows:\n  - {name: r, scenario: scenario.yaml}\n";
  return in;
}

TEST(Campaign, ResumeRefusesAChangedInputFileAndNamesIt) {
  const auto in = campaign_with_own_inputs("campaign-own-inputs");
  const auto dir = scratch("campaign-own-inputs-out");
  const std::string resume = "campaign " + in.spec.string() + " --out " + dir.string() + " --resume";
  const auto first = hil_command("campaign " + in.spec.string() + " --out " + dir.string(), dir);
  ASSERT_LE(first.exit_code, 1) << first.err;
  for (const auto& file : {in.profile, in.layout, in.nvm}) {
    const std::string original = read_file(file);
    std::ofstream(file, std::ios::app | std::ios::binary) << "\n# edited\n";
    const auto r = hil_command(resume, dir);
    EXPECT_EQ(r.exit_code, 2) << file << "\n" << r.err;
    EXPECT_NE(r.err.find(file.string() + " changed"), std::string::npos) << r.err;
    std::ofstream(file, std::ios::binary | std::ios::trunc) << original;
  }
  const auto again = hil_command(resume, dir);
  EXPECT_LE(again.exit_code, 1) << "the unchanged inputs are accepted again: " << again.err;
}

// A row with `calibrate:` calibrates each trial's unit through the loop (faces, rates) and runs the trial
// with its nvm.bin and calibration.json: the same unit uncalibrated (hil run at the trial's seed) errs more.
TEST(Campaign, CalibratedRowsRunEachTrialOnItsOwnCalibratedUnit) {
  const std::string spec = std::string(HIL_SOURCE_DIR) + "/tests/harness/campaign/data/campaign_calibrated.yaml";
  const auto dir = scratch("campaign-calibrated");
  const auto r = hil_command("campaign " + spec + " --out " + dir.string() + " -j1", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto results = results_of(dir);
  ASSERT_EQ(results.size(), 2u);
  for (const auto& [trial, line] : results) {
    EXPECT_EQ(line["status"], "ok") << line.dump();
    EXPECT_GT(line["calibration_wall_s"].get<double>(), 0.0);
    const auto raw = scratch("campaign-calibrated-raw" + std::to_string(trial));
    ASSERT_EQ(hil(std::string(HIL_SOURCE_DIR) + "/scenarios/rotation_60deg_1hz.yaml --seed " +
                      std::to_string(line["seed"].get<uint64_t>()) + " --transport inproc --out " + raw.string(),
                  raw).exit_code, 0);
    const double raw_angle = summary(raw)["pose"]["angle_error"]["max_deg"];
    EXPECT_LT(line["angle_error_deg"].get<double>(), 0.5 * raw_angle) << "trial " << trial;
    std::printf("trial %zu: max angle error %.3f deg uncalibrated, %.3f deg calibrated (calibration %.1f s)\n", trial, raw_angle,
                line["angle_error_deg"].get<double>(), line["calibration_wall_s"].get<double>());
  }
  // A calibration of another unit (the faces on the 4 x 5 cm board, the row's scenario without one) is a
  // bad spec, named by its field, and nothing is written.
  const auto bad = scratch("campaign-calibrated-bad");
  std::filesystem::create_directories(bad);
  const auto bad_spec = bad / "spec.yaml";
  std::ofstream(bad_spec) << "name: bad\nseed: 1\ntrials: 1\nrows:\n  - name: rotation\n    scenario: " << HIL_SOURCE_DIR
                          << "/scenarios/rotation_60deg_1hz.yaml\n    calibrate: {faces: " << HIL_SOURCE_DIR
                          << "/scenarios/calibration_static_faces.yaml, rates: " << HIL_SOURCE_DIR
                          << "/tests/harness/campaign/data/calibration_short_rates.yaml}\n";
  const auto refused = hil_command("campaign " + bad_spec.string() + " --out " + (bad / "out").string(), bad / "run");
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("rows[0].calibrate.faces"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("another unit"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(bad / "out"));
}

TEST(Campaign, ASecondCampaignOnTheSameFolderIsRefusedAndNamesTheHolder) {
  const auto dir = scratch("campaign-locked");
  const pid_t pid = start_campaign(kSpec, dir, "-j1");
  wait_for_lines(dir / "results.jsonl", 1);
  ASSERT_LT(lines_in(dir / "results.jsonl"), 12u) << "the first campaign finished too soon: the test proves nothing";
  for (const char* mode : {" --resume", ""}) {
    const auto r = hil_command("campaign " + kSpec + " --out " + dir.string() + " -j2" + mode, scratch("campaign-locked-second"));
    EXPECT_EQ(r.exit_code, 2) << mode << ": " << r.err;
    EXPECT_NE(r.err.find(dir.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("PID " + std::to_string(pid)), std::string::npos) << r.err;
    EXPECT_LT(r.wall_s, 5.0) << "refused at once";
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(dir.string() + ".log");
  EXPECT_EQ(lines_in(dir / "results.jsonl"), 12u);
  EXPECT_EQ(results_of(dir), results_of(reference()));
}

TEST(Campaign, ResumeKeepsTheFirstResultOfEachTrialAndReportsDuplicates) {
  const auto dir = scratch("campaign-duplicates");
  std::filesystem::copy(reference(), dir, std::filesystem::copy_options::recursive);
  // What two campaigns in one folder leave: the first row's trials twice, then another line for trial 0.
  const auto lines = lines_of(dir / "results.jsonl");
  {
    std::ofstream out(dir / "results.jsonl", std::ios::app);
    for (const auto& line : lines) {
      if (nlohmann::json::parse(line)["trial"].get<size_t>() < 6) out << line << "\n";
    }
    out << R"({"trial": 0, "row": "rotation", "seed": 1, "status": "crashed", "error": "worker killed"})" << "\n";
  }
  const auto r = hil_command("campaign " + kSpec + " --out " + dir.string() + " --resume", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("7 duplicate result lines dropped"), std::string::npos) << r.err;
  EXPECT_EQ(lines_in(dir / "results.jsonl"), 12u);
  EXPECT_EQ(results_of(dir), results_of(reference()));
  EXPECT_EQ(read_file(dir / "trials.csv"), read_file(reference() / "trials.csv"));
  EXPECT_EQ(summary(dir)["rows"], summary(reference())["rows"]);
  EXPECT_EQ(summary(dir)["duplicates_dropped"], 7);
}

TEST(Campaign, ResumeOfAFolderWithoutCampaignJsonIsABadInput) {
  const auto dir = scratch("campaign-not-a-campaign");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "notes.txt") << "not a campaign\n";
  const auto r = hil_command("campaign " + kSpec + " --out " + dir.string() + " --resume", dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(dir.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("campaign.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "results.jsonl"));
  EXPECT_FALSE(std::filesystem::exists(dir / "campaign.lock")) << "nothing is written into a folder not a campaign's";
}

// A tmpfs of its own: a disk that a test can fill.
// Every file under its final name is whole: what the reference holds, byte for byte, and no staging file.
void expect_nothing_torn(const std::filesystem::path& dir, const std::filesystem::path& reference) {
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find("partial"), std::string::npos) << "left behind: " << entry.path();
    if (name == "campaign.lock") continue;
    if (name == "summary.json") {
      EXPECT_FALSE(nlohmann::json::parse(read_file(entry.path()), nullptr, false).is_discarded()) << "torn: " << name;
    } else {
      EXPECT_EQ(read_file(entry.path()), read_file(reference / name)) << "torn: " << entry.path();
    }
  }
}

TEST(Campaign, DiskFullFailsNamingTheFileAndLeavesNothingTorn) {
  const auto disk = scratch("campaign-disk");
  const hil::test::SmallDisk small(disk);
  if (!small.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  const auto& ref = reference();
  size_t failures = 0;
  bool completed = false;
  // The report of a finished campaign, written with less and less room left: 0 to 2 MiB.
  for (size_t room_kib = 0; room_kib <= 2048 && !completed; room_kib = room_kib ? 2 * room_kib : 4) {
    const auto dir = disk / ("room" + std::to_string(room_kib));
    std::filesystem::create_directories(dir);
    for (const char* f : {"campaign.json", "results.jsonl"}) std::filesystem::copy_file(ref / f, dir / f);
    small.leave(room_kib * 1024);
    const auto r = hil_command("campaign " + kSpec + " --out " + dir.string() + " --resume",
                               scratch("campaign-disk-room" + std::to_string(room_kib)));
    small.unfill();
    completed = r.exit_code == 0;
    if (completed) break;
    ++failures;
    EXPECT_EQ(r.exit_code, 4) << room_kib << " KiB: " << r.err;
    EXPECT_NE(r.err.find(dir.string() + "/"), std::string::npos) << "names the file: " << r.err;
    expect_nothing_torn(dir, ref);
    std::filesystem::remove_all(dir);
  }
  EXPECT_GT(failures, 0u);
  EXPECT_TRUE(completed) << "2 MiB are enough for the report";
}

struct BadSpec {
  const char* name;
  const char* text;
  const char* expected;  // "line: field: message" after the file name
};

class BadCampaignSpecTest : public ::testing::TestWithParam<BadSpec> {};

TEST_P(BadCampaignSpecTest, IsRejectedWithFileLineAndField) {
  const auto& p = GetParam();
  const auto dir = scratch(std::string("bad-campaign-") + p.name);
  std::filesystem::create_directories(dir.parent_path());
  const std::string file = std::string(HIL_SOURCE_DIR) + "/tests/harness/campaign/data/.bad-" + p.name + "-" +
                           std::to_string(::getpid()) + ".yaml";
  std::ofstream(file) << p.text;
  const auto r = hil_command("campaign " + file + " --out " + (dir / "out").string(), dir);
  std::filesystem::remove(file);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(file + ":" + p.expected), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

INSTANTIATE_TEST_SUITE_P(
    Specs, BadCampaignSpecTest,
    ::testing::Values(
        BadSpec{"zero_trials", "name: x\nseed: 1\ntrials: 0\nrows:\n  - {name: r, scenario: ../../../../scenarios/static_level.yaml}\n",
                "3: trials: must be in [1, 1e+07], got 0"},
        BadSpec{"no_rows", "name: x\nseed: 1\ntrials: 2\n", "1: rows: must be a list"},
        BadSpec{"missing_scenario", "name: x\nseed: 1\ntrials: 2\nrows:\n  - {name: r, scenario: nosuch.yaml}\n",
                "5: rows[0].scenario: no scenario file"},
        BadSpec{"typo", "name: x\nseed: 1\ntrials: 2\ntrails: 3\nrows:\n  - {name: r, scenario: ../../../../scenarios/static_level.yaml}\n",
                "4: trails: unknown field"},
        BadSpec{"unknown_row_in_pass",
                "name: x\nseed: 1\ntrials: 2\nrows:\n  - {name: r, scenario: ../../../../scenarios/static_level.yaml}\n"
                "pass:\n  - {row: q, statistic: me_angle_deg, below: 1}\n",
                "7: pass[0].row: no row named 'q'"},
        BadSpec{"bad_paper_figure",
                "name: x\nseed: 1\ntrials: 2\nrows:\n  - name: r\n    scenario: ../../../../scenarios/static_level.yaml\n"
                "    paper: {me_angle_deg: lots}\n",
                "7: rows[0].paper.me_angle_deg: must be a number"},
        BadSpec{"fractional_trials", "name: x\nseed: 1\ntrials: 2.5\nrows:\n  - {name: r, scenario: ../../../../scenarios/static_level.yaml}\n",
                "3: trials: must be a whole number, got 2.5"},
        BadSpec{"fractional_seed", "name: x\nseed: 1.5\ntrials: 2\nrows:\n  - {name: r, scenario: ../../../../scenarios/static_level.yaml}\n",
                "2: seed: must be a whole number"},
        BadSpec{"row_name_with_a_slash",
                "name: x\nseed: 1\ntrials: 2\nrows:\n  - {name: ../r, scenario: ../../../../scenarios/static_level.yaml}\n",
                "5: rows[0].name: must be letters, digits, '_', '-' or '.'"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Campaign, BadShardIsAUsageError) {
  const auto dir = scratch("campaign-bad-shard");
  EXPECT_EQ(hil_command("campaign " + kSpec + " --out " + dir.string() + " --shard 2/2", dir).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace hil::test
