// `hil campaign` and `hil merge` as a user runs them: determinism across worker counts, resume after a
// kill, shards merged, and bad specs.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>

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
  std::filesystem::create_directories(dir.parent_path());
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string out = dir.string() + ".log";
    ::freopen(out.c_str(), "w", stderr);
    ::freopen(out.c_str(), "w", stdout);
    ::execl((std::string(HIL_BIN_DIR) + "/hil").c_str(), "hil", "campaign", kSpec.c_str(), "--out", dir.c_str(), "-j2",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill it (no chance to clean up) once a few trials are on disk.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (lines_in(dir / "results.jsonl") < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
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
}

TEST(Campaign, TwoShardsMergedEqualOneUnshardedRun) {
  const auto a = scratch("campaign-shard0"), b = scratch("campaign-shard1"), merged = scratch("campaign-merged");
  ASSERT_EQ(hil_command("campaign " + kSpec + " --out " + a.string() + " --shard 0/2", a).exit_code, 0);
  // The second shard's index comes from the environment, as in a Slurm job array.
  ASSERT_EQ(hil_command("campaign " + kSpec + " --out " + b.string(), b, "SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2").exit_code, 0);
  EXPECT_EQ(results_of(a).size(), 6u);
  EXPECT_EQ(results_of(b).size(), 6u);
  EXPECT_EQ(results_of(b).count(1), 1u);
  const auto r = hil_command("merge " + kSpec + " " + a.string() + " " + b.string() + " --out " + merged.string(), merged);
  ASSERT_EQ(r.exit_code, 0) << r.err;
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
                "7: rows[0].paper.me_angle_deg: must be a number"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Campaign, BadShardIsAUsageError) {
  const auto dir = scratch("campaign-bad-shard");
  EXPECT_EQ(hil_command("campaign " + kSpec + " --out " + dir.string() + " --shard 2/2", dir).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace hil::test
