// `hil test` as CI runs it: the exit code of the worst scenario, a JUnit file that a JUnit reader
// accepts with a case per scenario and per expectation, the Markdown table, and bad input refused
// before anything runs.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "../run_helpers.hpp"
#include "junit_report.hpp"

namespace {

using hil::test::hil_command;
using hil::test::read_file;
using hil::test::junit_report;
using hil::test::scratch;

const std::string kDir = "tests/harness/regression/";

TEST(Suite, TheWorstResultIsTheExitCodeAndTheJunitHoldsEveryCase) {
  const auto dir = scratch("suite-mixed");
  const auto r = hil_command("test " + kDir + "expect_pass.yaml " + kDir + "expect_mixed.yaml -j 2 --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 1) << r.err << r.out;
  EXPECT_NE(r.out.find("[1/2]"), std::string::npos) << "a progress line per scenario:\n" << r.out;
  EXPECT_NE(r.out.find("[2/2]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed      expect_mixed"), std::string::npos) << r.out;
  // Two "run" cases, 4 + 12 expectations; the two failed expectations of expect_mixed.
  const std::string report = junit_report(dir / "junit.xml");
  EXPECT_NE(report.find("tests=18 failures=2"), std::string::npos) << report;
  EXPECT_NE(report.find("FAILED expect_mixed :: pose.angle_error.max_deg"), std::string::npos) << report;
  const std::string md = read_file(dir / "summary.md");
  EXPECT_NE(md.find("| expect_mixed | failed | 10 / 12 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| expect_pass | passed | 4 / 4 |"), std::string::npos) << md;
  EXPECT_TRUE(std::filesystem::exists(dir / "expect_pass" / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "expect_mixed" / "junit.xml"));
  const auto suite = nlohmann::json::parse(read_file(dir / "suite.json"));
  EXPECT_EQ(suite["exit_code"], 1);
}

TEST(Suite, AllPassingIsExitZero) {
  const auto dir = scratch("suite-pass");
  const auto r = hil_command("test " + kDir + "expect_pass.yaml --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(junit_report(dir / "junit.xml").find("tests=5 failures=0"), std::string::npos);
}

TEST(Suite, ABadScenarioIsRefusedBeforeAnythingRuns) {
  const auto dir = scratch("suite-bad");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bad.yaml") << "name: bad\nduration_s: 1\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\n"
                                  << "expect:\n  summary:\n    radio.no_such_figure: {max: 0}\n";
  const auto r = hil_command("test " + kDir + "expect_pass.yaml " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string(), dir / "hil");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.yaml:10: expect.summary.radio.no_such_figure: summary.json has no such path"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Suite, ASuiteFileListsScenariosRelativeToItself) {
  const auto dir = scratch("suite-file");
  std::filesystem::create_directories(dir);
  const std::string source = HIL_SOURCE_DIR;
  std::ofstream(dir / "mine.yaml") << "suite: mine\nscenarios:\n  - " << source << "/" << kDir << "expect_pass.yaml\n";
  const auto r = hil_command("test " + (dir / "mine.yaml").string() + " --out " + (dir / "out").string(), dir / "hil");
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(read_file(dir / "out" / "junit.xml").find("testsuite name=\"mine\""), std::string::npos);
}

}  // namespace
