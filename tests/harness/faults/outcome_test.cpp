// The outcome classes of docs/fault-injection.md ("Outcomes") on constructed runs: a twin of 2 s at
// 200 scans/s, and faulty copies of it made to be each class.
#include <gtest/gtest.h>

#include "hil/faults/outcome.hpp"

namespace hil::harness {
namespace {

constexpr double kScanPeriodS = 0.005, kDurationS = 2.0, kFaultStartS = 1.0;

RunOutputs constructed_twin() {
  RunOutputs r;
  r.summary = {{"status", "ok"},
               {"channels", {{{"name", "acc_x"}, {"lsb", 0.012}}, {{"name", "gyro_x"}, {"lsb", 0.18}}}},
               {"radio", {{"crc_rejected", 0}, {"header_rejected", 0}, {"sequence_gaps", 0},
                          {"end_to_end", {{"intervals_failed", 0}}}}},
               {"status_stream", {{"fault_flags_raised", nlohmann::json::array()}, {"reboots", nlohmann::json::array()}}}};
  r.samples.name = "samples";
  r.pose.name = "pose";
  r.status.name = "status";
  for (int k = 0; k * kScanPeriodS < kDurationS; ++k) {
    const double t = (k + 1) * kScanPeriodS;
    StreamRecord s{t, k / 4, {double(k / 4)}};
    for (int c = 0; c < 7; ++c) s.values.push_back(2048 + (k % 3));  // codes with some noise
    r.samples.records.push_back(s);
    r.pose.records.push_back({t, -1, {0, 0, 0, 0, 0, 0}});
  }
  for (double t : {0.0, 1.0, 2.0}) r.status.records.push_back({t, -1, std::vector<double>(20, 0.0)});
  return r;
}

// The faulty run's codes of channel 0 offset by `lsb` over [from, to).
void offset_codes(RunOutputs& r, double from, double to, double lsb) {
  for (auto& s : r.samples.records) {
    if (s.t_s >= from && s.t_s < to) s.values[1] += lsb;
  }
}

void raise_flag(RunOutputs& r, const std::string& flag, double t_s) {
  r.summary["status_stream"]["fault_flags_raised"].push_back({{"flag", flag}, {"t_s", t_s}});
}

TEST(Outcome, AnIdenticalRunIsMasked) {
  const RunOutputs twin = constructed_twin();
  const Outcome o = classify_outcome(twin, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "masked");
  EXPECT_FALSE(o.first_alarm);
  EXPECT_EQ(o.samples_compared, twin.samples.records.size());
  EXPECT_EQ(o.samples_deviating, 0u);
}

TEST(Outcome, CodesWithinTheToleranceAreMasked) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  offset_codes(faulty, kFaultStartS, kDurationS, 2);  // the tolerance is 2 LSB: 2 is still the same
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "masked");
  EXPECT_EQ(o.max_code_difference_lsb, 2);
  offset_codes(faulty, kFaultStartS, kFaultStartS + 0.01, 1);  // 3 LSB in two scans: out
  EXPECT_EQ(classify_outcome(faulty, twin, kFaultStartS).cls, "sdc");
}

TEST(Outcome, ADeviationWithoutAlarmIsSilentDataCorruption) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  offset_codes(faulty, 1.2, 1.3, 40);
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "sdc") << o.reason;
  EXPECT_NEAR(*o.first_deviation_t_s, 1.2, 1e-9);
  EXPECT_NEAR(*o.last_deviation_t_s, 1.295, 1e-9);
  EXPECT_EQ(o.samples_deviating, 20u);
  EXPECT_FALSE(o.within_tolerance);
}

TEST(Outcome, APoseBeyondItsBoundsWithoutAlarmIsSilentDataCorruption) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  // Bounds over the 1.995-s pose: 2 LSB · 0.18 deg/s · T and 2 · 0.012 m/s² · T²/2.
  for (auto& p : faulty.pose.records) p.values[4] = p.t_s > 1.5 ? 1.0 : 0.0;
  Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_NEAR(o.pose_angle_bound_deg, 2 * 0.18 * 1.995, 1e-9);
  EXPECT_EQ(o.cls, "sdc") << o.reason;
  EXPECT_EQ(o.samples_deviating, 0u);
  // Wrapped: 359.9° from the twin is 0.1° away, within the bound.
  for (auto& p : faulty.pose.records) p.values[4] = p.t_s > 1.5 ? 359.9 : 0.0;
  o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "masked") << o.reason;
  for (auto& p : faulty.pose.records) p.values = {0, 0, p.t_s > 1.5 ? 0.1 : 0.0, 0, 0, 0};
  EXPECT_EQ(classify_outcome(faulty, twin, kFaultStartS).cls, "sdc");  // 0.1 m > 0.048 m
}

TEST(Outcome, AFlagRaisedWhileTheStreamStaysOffIsDetectedWithItsLatency) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  offset_codes(faulty, kFaultStartS, kDurationS, 500);
  raise_flag(faulty, "plausibility", 1.25);
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "detected") << o.reason;
  ASSERT_TRUE(o.first_alarm);
  EXPECT_EQ(o.first_alarm->kind, "fault_flag");
  EXPECT_EQ(o.first_alarm->what, "plausibility");
  EXPECT_NEAR(*o.detection_latency_s, 0.25, 1e-9);
  EXPECT_FALSE(o.recovered);
}

TEST(Outcome, AnAlarmAndAStreamBackWithinToleranceIsDetectedAndRecovered) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  offset_codes(faulty, kFaultStartS, 1.4, 500);
  raise_flag(faulty, "stuck", 1.1);
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "detected_and_recovered") << o.reason;
  EXPECT_NEAR(*o.detection_latency_s, 0.1, 1e-9);
  // Back only in the last 0.25 s (the recovery window): not recovered.
  offset_codes(faulty, 1.4, 1.9, 500);
  EXPECT_EQ(classify_outcome(faulty, twin, kFaultStartS).cls, "detected");
}

TEST(Outcome, AFlagTheTwinAlsoRaisesOrOneBeforeTheFaultIsNoAlarm) {
  RunOutputs twin = constructed_twin();
  raise_flag(twin, "nvm_invalid", 0.0);
  RunOutputs faulty = twin;
  raise_flag(faulty, "noisy", 0.5);  // before the fault's start: not the fault's
  offset_codes(faulty, 1.5, 1.6, 10);
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "sdc") << o.reason;
  EXPECT_EQ(o.alarms, 0u);
}

TEST(Outcome, CrcRejectsAboveTheTwinsAreAnAlarmAtThePacketAfterTheLoss) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  // One packet of 4 scans lost at 1.2 s (scans 1.205 … 1.22).
  auto& s = faulty.samples.records;
  s.erase(std::remove_if(s.begin(), s.end(), [](const StreamRecord& r) { return r.t_s > 1.2025 && r.t_s < 1.2225; }), s.end());
  faulty.summary["radio"]["crc_rejected"] = 1;
  faulty.summary["radio"]["sequence_gaps"] = 1;
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "detected_and_recovered") << o.reason;
  EXPECT_EQ(o.samples_missing, 4u);
  ASSERT_TRUE(o.first_alarm);
  EXPECT_EQ(o.alarms, 2u);
  EXPECT_NEAR(o.first_alarm->t_s, 1.225, 1e-9);
  // The same counts in the twin: the loss is the channel's, not the fault's, and goes unnoticed.
  RunOutputs lossy_twin = twin;
  lossy_twin.summary["radio"] = faulty.summary["radio"];
  EXPECT_EQ(classify_outcome(faulty, lossy_twin, kFaultStartS).cls, "sdc");
}

TEST(Outcome, AnEndToEndFailureIsAnAlarmAtTheStatusPacketClosingTheInterval) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  offset_codes(faulty, 1.3, 1.32, 7);
  faulty.summary["radio"]["end_to_end"]["intervals_failed"] = 1;
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "detected_and_recovered") << o.reason;
  EXPECT_EQ(o.first_alarm->kind, "end_to_end");
  EXPECT_NEAR(o.first_alarm->t_s, 2.0, 1e-9);
  EXPECT_NEAR(*o.detection_latency_s, 1.0, 1e-9);
}

TEST(Outcome, AResetTheTwinDidNotHaveIsAnAlarm) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  offset_codes(faulty, 1.0, 1.5, 300);
  faulty.summary["status_stream"]["reboots"].push_back({{"first_status_t_s", 1.45}, {"reset_cause", "watchdog"}});
  const Outcome o = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(o.cls, "detected_and_recovered") << o.reason;
  EXPECT_EQ(o.first_alarm->kind, "reset");
  EXPECT_EQ(o.first_alarm->what, "watchdog reset");
}

TEST(Outcome, ANodeThatDiedIsACrashAndOneThatStoppedAnsweringAHang) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  faulty.summary["status"] = "failed";
  faulty.summary["error"] = {{"node", "firmware"}, {"t_s", 1.25}, {"what", "node 'firmware' (pid 7) killed by signal 6"}};
  const Outcome crash = classify_outcome(faulty, twin, kFaultStartS);
  EXPECT_EQ(crash.cls, "crash");
  // The pid differs on every run; the reason, in a campaign's result lines, must not.
  EXPECT_EQ(crash.reason, "a node died: node 'firmware' killed by signal 6");
  faulty.summary["error"]["what"] = "node 'device' did not answer within 10 s of wall time at t = 1.25 s";
  EXPECT_EQ(classify_outcome(faulty, twin, kFaultStartS).cls, "hang");
}

TEST(Outcome, AFirmwareThatStopsSendingForGoodIsAHangEvenWithAnAlarm) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  auto& s = faulty.samples.records;
  s.erase(std::remove_if(s.begin(), s.end(), [](const StreamRecord& r) { return r.t_s > 0.4; }), s.end());
  faulty.summary["radio"]["sequence_gaps"] = 0;
  raise_flag(faulty, "stuck", 1.0);
  const Outcome o = classify_outcome(faulty, twin, 0.3);
  EXPECT_EQ(o.cls, "hang") << o.reason;
  // Silent for less than the hang threshold at the end: not a hang, a detected loss.
  RunOutputs late = twin;
  auto& l = late.samples.records;
  l.erase(std::remove_if(l.begin(), l.end(), [](const StreamRecord& r) { return r.t_s > 1.0; }), l.end());
  late.summary["radio"]["sequence_gaps"] = 1;
  EXPECT_EQ(classify_outcome(late, twin, 0.9).cls, "detected");
}

TEST(Outcome, TheJsonBlockNamesTheClassAndTheFirstAlarm) {
  const RunOutputs twin = constructed_twin();
  RunOutputs faulty = twin;
  raise_flag(faulty, "rail", 1.5);
  const auto j = outcome_json(classify_outcome(faulty, twin, kFaultStartS));
  EXPECT_EQ(j["class"], "detected_and_recovered");
  EXPECT_EQ(j["first_alarm"]["kind"], "fault_flag");
  EXPECT_DOUBLE_EQ(j["detection_latency_s"].get<double>(), 0.5);
  const auto masked = outcome_json(classify_outcome(twin, twin, kFaultStartS));
  EXPECT_TRUE(masked["first_alarm"].is_null());
  EXPECT_TRUE(masked["detection_latency_s"].is_null());
}

}  // namespace
}  // namespace hil::harness
