// A scenario's `expect:` block through `hil run` as a user runs it: a failed expectation is exit 1 and
// names itself, with expected and actual, in the output, summary.json and junit.xml; a bad path or a
// bound that cannot apply is exit 2 before anything runs or is written.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "../run_helpers.hpp"
#include "junit_report.hpp"

namespace {

using hil::test::hil;
using hil::test::junit_report;
using hil::test::scratch;
using hil::test::summary;

const std::string kDir = "tests/harness/regression/";

TEST(Expectations, AFailedExpectationIsExitOneAndNamesItselfEverywhere) {
  const auto dir = scratch("expect-mixed");
  const auto r = hil(kDir + "expect_mixed.yaml --quiet --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // --quiet still prints the verdicts of a failed run.
  EXPECT_NE(r.out.find("expectations: 10 passed, 2 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAIL pose.angle_error.max_deg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expected <= 0.01, actual 0.7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAIL a software reset in [0, 2.5] s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("PASS a watchdog reset in [1, 1.2] s"), std::string::npos) << r.out;

  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "ok") << "the run itself went fine";
  EXPECT_EQ(s["expectations"]["passed"], 10);
  EXPECT_EQ(s["expectations"]["failed"], 2);
  for (const auto& e : s["expectations"]["list"]) {
    const bool should_fail = e["name"] == "pose.angle_error.max_deg" || e["name"] == "a software reset in [0, 2.5] s";
    EXPECT_EQ(e["passed"].get<bool>(), !should_fail) << e.dump();
    EXPECT_GT(e["scenario_line"].get<int>(), 15) << e.dump();
  }
  const std::string report = junit_report(dir / "junit.xml");
  EXPECT_NE(report.find("tests=12 failures=2"), std::string::npos) << report;
  EXPECT_NE(report.find("FAILED expect_mixed :: pose.angle_error.max_deg"), std::string::npos) << report;
}

TEST(Expectations, AllHoldingIsExitZeroAndAFaultFlagIsTimed) {
  const auto dir = scratch("expect-pass");
  const auto r = hil(kDir + "expect_pass.yaml --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("expectations: 4 passed, 0 failed"), std::string::npos) << r.out;
  const auto s = summary(dir);
  bool stuck = false;
  for (const auto& raised : s["status_stream"]["fault_flags_raised"]) {
    if (raised["flag"] != "stuck") continue;
    stuck = true;
    // 200 unchanged scans at 200 Hz, seen in the first status packet after them.
    EXPECT_NEAR(raised["t_s"].get<double>(), 1.0, 0.01);
  }
  EXPECT_TRUE(stuck) << s["status_stream"].dump();
  EXPECT_NE(junit_report(dir / "junit.xml").find("tests=4 failures=0"), std::string::npos);
}

// `hil run FILE --out DIR/out` on a scenario whose `expect:` is `expect_yaml` must exit 2 naming `message`.
void expect_refused(const std::string& name, const std::string& expect_yaml, const std::string& message) {
  const auto dir = scratch("expect-bad-" + name);
  std::filesystem::create_directories(dir);
  const auto file = dir / "s.yaml";
  std::ofstream(file) << "name: x\nduration_s: 1\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\n"
                      << expect_yaml;
  const auto r = hil(file.string() + " --out " + (dir / "out").string(), dir / "hil");
  EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << name << "\nexpected: " << message << "\nstderr: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out")) << name << ": nothing runs or is written";
}

TEST(Expectations, APathSummaryJsonNeverHoldsIsBadInputBeforeTheRun) {
  expect_refused("path", "expect:\n  summary:\n    radio.sequence_gap: {max: 0}\n",
                 "s.yaml:10: expect.summary.radio.sequence_gap: summary.json has no such path");
  expect_refused("element", "expect:\n  summary:\n    channels[gyro_z].rms: {max: 0}\n",
                 "s.yaml:10: expect.summary.channels[gyro_z].rms: summary.json has no such path");
  expect_refused("malformed", "expect:\n  summary:\n    radio..gaps: {max: 0}\n",
                 "s.yaml:10: expect.summary.radio..gaps: is not a summary.json path");
}

TEST(Expectations, ABoundThatCannotApplyIsBadInput) {
  expect_refused("max-on-text", "expect:\n  summary:\n    firmware_status.reset_cause: {max: 1}\n",
                 "s.yaml:10: expect.summary.firmware_status.reset_cause.max: applies to numbers only");
  expect_refused("excludes-on-number", "expect:\n  summary:\n    radio.sequence_gaps: {excludes: [x]}\n",
                 "expect.summary.radio.sequence_gaps.excludes: applies to lists only");
  expect_refused("no-bound", "expect:\n  summary:\n    radio.sequence_gaps: {}\n",
                 "expect.summary.radio.sequence_gaps: needs at least one of max, min, equals, excludes, includes");
  expect_refused("typo", "expect:\n  summary:\n    radio.sequence_gaps: {maximum: 0}\n",
                 "s.yaml:10: expect.summary.radio.sequence_gaps.maximum: unknown field");
  expect_refused("channel", "expect:\n  channels:\n    - {channel: gyro_q, rms_error: {max: 1}}\n",
                 "expect.channels[0].channel: must be one of");
  expect_refused("window", "expect:\n  channels:\n    - {channel: gyro_z, from_s: 0, to_s: 2, mean: {max: 1}}\n",
                 "expect.channels[0].to_s: must be in [0, 1] s (the run's duration), got 2");
  expect_refused("flag", "expect:\n  events:\n    - {fault_flag: stuk, after_s: 0, within_ms: 10}\n",
                 "expect.events[0].fault_flag: must be one of");
  expect_refused("event", "expect:\n  events:\n    - {from_s: 0}\n",
                 "expect.events[0]: needs exactly one of reset or fault_flag");
  expect_refused("empty", "expect:\n  summary: {}\n", "expect: holds no expectation");
}

}  // namespace
