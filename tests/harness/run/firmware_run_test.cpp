// The firmware in closed loop (`hil run` over real processes): thermal zeroing on a temperature ramp,
// NVM images that are corrupt or missing, the downlink's commands and acknowledgements, a hang that the
// watchdog must end, and the sequence number wrapping twice.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "../run_helpers.hpp"

namespace {

using hil::test::hil;
using hil::test::scratch;
using hil::test::summary;

const std::string kDir = "tests/harness/run/firmware/";

void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

bool has_flag(const nlohmann::json& names, const std::string& name) {
  for (const auto& n : names) {
    if (n == name) return true;
  }
  return false;
}

// Mean of a samples.csv column over device time [from_s, to_s).
double column_mean(const std::filesystem::path& csv, const std::string& column, double from_s, double to_s) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream header(line);
    for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  }
  const auto index = static_cast<size_t>(std::find(names.begin(), names.end(), column) - names.begin());
  EXPECT_LT(index, names.size()) << column;
  double sum = 0;
  size_t n = 0;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::vector<double> values;
    for (std::string v; std::getline(row, v, ',');) values.push_back(std::stod(v));
    if (values.size() <= index || values[0] < from_s || values[0] >= to_s) continue;
    sum += values[index];
    ++n;
  }
  EXPECT_GT(n, 0u);
  return n > 0 ? sum / static_cast<double>(n) : NAN;
}

// The device model's gyro offset on the zeroing test profile: 4.5 deg/s/°C · (T − 25 °C), the unit at the
// air's temperature (no lag), the air ramping from 30 °C at 0.02 °C/s.
double model_offset_deg_s(double t_s) { return 4.5 * (30.0 + 0.02 * std::min(t_s, 60.0) - 25.0); }

// Stated bound of the zeroing: LM335 code 0.0122 °C (0.055 deg/s), one status period of lag on the ramp
// (0.02 °C = 0.09 deg/s), the digital remainder's rounding (half a code, 0.09 deg/s).
constexpr double kZeroingBound_deg_s = 0.3;

TEST(FirmwareRun, ThermalZeroingHoldsTheGyroOffsetOnARampAndWithoutItTheOffsetDriftsAsModelled) {
  const auto on = scratch("zeroing-on"), off = scratch("zeroing-off");
  for (const auto& [file, dir] : {std::pair{"zeroing_ramp.yaml", on}, std::pair{"zeroing_ramp_off.yaml", off}}) {
    const auto r = hil(kDir + file + " --transport inproc --out " + dir.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  // Windows of 2 s after the first status packet and its DAC trim have reached the chain (t >= 2 s).
  for (double from_s : {2.0, 20.0, 40.0, 58.0}) {
    for (const char* gyro : {"gyro_x_deg_s", "gyro_y_deg_s", "gyro_z_deg_s"}) {
      EXPECT_NEAR(column_mean(on / "samples.csv", gyro, from_s, from_s + 2), 0.0, kZeroingBound_deg_s)
          << gyro << " at " << from_s << " s, zeroing on";
      EXPECT_NEAR(column_mean(off / "samples.csv", gyro, from_s, from_s + 2), model_offset_deg_s(from_s + 1), 0.3)
          << gyro << " at " << from_s << " s, zeroing off: the model's drift";
    }
  }
  // The coarse part went to the DAC: 22.5 deg/s at 30 °C is 15.1 mV, 12.9 codes of 1.17 mV below mid.
  const auto s_on = summary(on), s_off = summary(off);
  for (int code : s_on["firmware_status"]["dac_codes"]) EXPECT_EQ(code, 128 + 13);
  for (int code : s_off["firmware_status"]["dac_codes"]) EXPECT_EQ(code, 128);
  EXPECT_EQ(s_on["nvm"]["thermal_zeroing"], true);
  EXPECT_FALSE(has_flag(s_on["status_stream"]["fault_flags_seen_names"], "thermal_out_of_range"));
  EXPECT_FALSE(has_flag(s_on["status_stream"]["fault_flags_seen_names"], "nvm_invalid"));
}

TEST(FirmwareRun, CorruptOrMissingNvmBootsOnNominalValuesWithTheFlagSet) {
  for (const std::string nvm : {"corrupt", "missing"}) {
    const auto dir = scratch("nvm-" + nvm);
    // The zeroing ramp with a bad image: the firmware runs, flags it, and zeroes with the nominal table
    // (zero offsets), so the gyros drift as with zeroing off.
    std::string text = hil::test::read_file(std::string(HIL_SOURCE_DIR) + "/" + kDir + "zeroing_ramp.yaml");
    replace_once(text, "  thermal_zeroing: true", "  thermal_zeroing: true\n  nvm: " + nvm);
    replace_once(text, "profile: zeroing_test.yaml",
                 "profile: " + std::string(HIL_SOURCE_DIR) + "/" + kDir + "zeroing_test.yaml");
    replace_once(text, "duration_s: 62", "duration_s: 6");
    std::filesystem::create_directories(dir.parent_path());
    const auto scenario = dir.string() + ".yaml";
    std::ofstream(scenario) << text;
    const auto r = hil(scenario + " --transport inproc --out " + dir.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto s = summary(dir);
    EXPECT_EQ(s["status"], "ok");
    EXPECT_TRUE(has_flag(s["firmware_status"]["fault_flag_names"], "nvm_invalid")) << nvm;
    EXPECT_EQ(s["radio"]["packets_received"], s["radio"]["packets_sent"]);
    EXPECT_GT(s["radio"]["sample_packets"].get<int>(), 250);
    for (int code : s["firmware_status"]["dac_codes"]) EXPECT_EQ(code, 128) << "nominal table: no trim";
    EXPECT_NEAR(column_mean(dir / "samples.csv", "gyro_x_deg_s", 3, 5), model_offset_deg_s(4), 0.3);
    EXPECT_EQ(std::filesystem::exists(dir / "nvm.bin"), nvm == "corrupt");
  }
}

TEST(FirmwareRun, CommandsAreAcknowledgedAndMalformedOnesRejectedAndCounted) {
  const auto dir = scratch("commands");
  const auto r = hil(kDir + "commands.yaml --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  const auto& c = s["commands"];
  EXPECT_EQ(c["sent"], 8);
  EXPECT_EQ(c["accepted"], 6);
  EXPECT_EQ(c["rejected"], 2);
  EXPECT_EQ(c["unanswered"], 0);
  EXPECT_EQ(c["accounted"], true);
  EXPECT_EQ(c["by_status"]["refused"], 1) << "set_rate while transmitting";
  EXPECT_EQ(c["by_status"]["bad_argument"], 1) << "a 500 us scan period";
  EXPECT_EQ(c["raw_packets_sent"], 3);
  EXPECT_EQ(c["acks_unmatched"], 1) << "the unknown type's acknowledgement names sequence 0x7777";
  // The firmware's own count: 9 CRC-good packets (8 commands + the unknown type); 4 rejections (bad
  // argument, unknown type, bad CRC, header of version 2).
  const auto& fw = s["firmware_status"];
  EXPECT_EQ(fw["commands_received"], 9);
  EXPECT_EQ(fw["commands_rejected"], 4);
  EXPECT_EQ(fw["scan_period_us"], 10000) << "set_rate 100 Hz while stopped";
  EXPECT_EQ(fw["transmitting"], false) << "the last command stops the samples";
  EXPECT_EQ(fw["battery_mv"], 3700);
  EXPECT_EQ(s["radio"]["sequence_gaps"], 0);
  EXPECT_EQ(s["radio"]["end_to_end"]["intervals_failed"], 0);
  EXPECT_GT(s["radio"]["end_to_end"]["intervals_checked"].get<int>(), 0);
  EXPECT_EQ(s["device"]["downlink_bytes_out"], c["downlink_bytes"]);
}

TEST(FirmwareRun, CommandRunsAreBitIdenticalOnEveryTransport) {
  std::string first;
  for (const std::string transport : {"inproc", "ipc", "tcp"}) {
    const auto dir = scratch("commands-" + transport);
    const auto r = hil(kDir + "commands.yaml --transport " + transport + " --out " + dir.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string sha = hil::test::sha256_of(dir / "radio.bin");
    if (first.empty()) first = sha;
    EXPECT_EQ(sha, first) << transport;
  }
}

TEST(FirmwareRun, AHangIsEndedByTheWatchdogAndTheStatusStreamShowsTheReset) {
  const auto dir = scratch("watchdog");
  const auto r = hil(kDir + "watchdog.yaml --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  ASSERT_EQ(s["firmware_resets"].size(), 2u);
  // The self-test's bytes arrive at about 1.0027 s; the last kick is at the scan before, the reset one
  // watchdog timeout (100 ms) later.
  EXPECT_EQ(s["firmware_resets"][0]["cause"], "watchdog");
  EXPECT_NEAR(s["firmware_resets"][0]["t_s"].get<double>(), 1.100, 0.006);
  EXPECT_EQ(s["firmware_resets"][1]["cause"], "software") << "the reset command at 2.5 s";
  const auto& reboots = s["status_stream"]["reboots"];
  ASSERT_EQ(reboots.size(), 2u);
  EXPECT_EQ(reboots[0]["reset_cause"], "watchdog");
  EXPECT_EQ(reboots[0]["resets"], 1);
  EXPECT_EQ(reboots[1]["reset_cause"], "software");
  EXPECT_EQ(reboots[1]["resets"], 2);
  EXPECT_TRUE(has_flag(s["status_stream"]["fault_flags_seen_names"], "watchdog_reset"));
  EXPECT_EQ(s["commands"]["by_status"]["ok"], 2) << "both acknowledged before the reset";
  // The sequence number goes on across warm resets: no gap, no duplicate, everything accounted for.
  EXPECT_EQ(s["radio"]["sequence_gaps"], 0);
  EXPECT_EQ(s["radio"]["duplicates"], 0);
  EXPECT_EQ(s["radio"]["accounted"], true);
  EXPECT_EQ(s["radio"]["uart_bytes_lost_at_reset"], 0);
  // Both reboots recognised from their boot markers, the counts going on across them, and the
  // end-to-end check resumed after each (the interval across a reboot is unverifiable, not failed).
  EXPECT_EQ(s["radio"]["reboots_seen"], 2);
  EXPECT_EQ(s["radio"]["packets_received"], s["radio"]["packets_sent"]);
  EXPECT_EQ(s["radio"]["end_to_end"]["intervals_failed"], 0);
  EXPECT_GE(s["radio"]["end_to_end"]["intervals_unverifiable"].get<int>(), 2);
  EXPECT_GT(s["radio"]["end_to_end"]["intervals_checked"].get<int>(), 0);
}

TEST(FirmwareRun, AnOverloadedLinkCountsThePacketsLostAfterTheLastOneReceived) {
  const auto dir = scratch("overload");
  const auto r = hil(kDir + "overload.yaml --transport inproc --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  const auto& radio = s["radio"];
  const auto sent = radio["packets_sent"].get<uint64_t>(), received = radio["packets_received"].get<uint64_t>();
  EXPECT_GT(sent, 200u) << "400 Hz from 0.8 s: 100 sample packets a second";
  EXPECT_LT(received, sent / 2) << "the air carries 3840 of the 5759 B/s";
  EXPECT_EQ(radio["packets_dropped_in_firmware"], 0) << "the UART carries the traffic: the loss is the air's";
  EXPECT_GT(radio["packets_lost_after_last_received"].get<uint64_t>(), 0u);
  EXPECT_EQ(sent, received + radio["packets_lost"].get<uint64_t>());
  EXPECT_EQ(radio["accounted"], true);
  EXPECT_EQ(radio["link_status"], "lossy");
  EXPECT_GT(s["device"]["modem_overflow_bytes"].get<uint64_t>(), 0u);
  ASSERT_TRUE(s.contains("warnings"));
  EXPECT_NE(s["warnings"].dump().find("packets lost on the link"), std::string::npos) << s["warnings"].dump();
}

TEST(FirmwareRun, ALostCommandIsRetransmittedAndThenAcknowledged) {
  const auto dir = scratch("retransmit-lost");
  const auto r = hil(kDir + "retransmit_lost.yaml --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  const auto& c = s["commands"];
  ASSERT_EQ(c["list"].size(), 2u);
  EXPECT_EQ(c["list"][0]["attempts"], 1) << "the self-test's acknowledgement leaves before the hang";
  EXPECT_EQ(c["list"][1]["command"], "stop");
  EXPECT_EQ(c["list"][1]["attempts"], 2) << "lost in the hang, sent again after the timeout";
  EXPECT_EQ(c["list"][1]["status"], "ok");
  EXPECT_EQ(c["retransmissions"], 1);
  EXPECT_EQ(c["unanswered"], 0);
  EXPECT_EQ(s["firmware_status"]["transmitting"], false) << "the retransmitted stop was executed";
  EXPECT_EQ(s["firmware_resets"].size(), 1u);
}

TEST(FirmwareRun, ARetransmittedCommandIsAnsweredButNotExecutedTwice) {
  const auto dir = scratch("retransmit-duplicate");
  const auto r = hil(kDir + "retransmit_duplicate.yaml --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  const auto& c = s["commands"];
  ASSERT_EQ(c["list"].size(), 2u);
  for (const auto& command : c["list"]) {
    EXPECT_EQ(command["attempts"], 2) << command.dump();
    EXPECT_EQ(command["status"], "ok") << command.dump();
    EXPECT_EQ(command["duplicate_acks"], 1) << "the copy is answered too: " << command.dump();
  }
  // One software reset and one watchdog reset: neither copy was executed again.
  ASSERT_EQ(s["firmware_resets"].size(), 2u) << s["firmware_resets"].dump();
  EXPECT_EQ(s["firmware_resets"][0]["cause"], "software");
  EXPECT_EQ(s["firmware_resets"][1]["cause"], "watchdog");
  EXPECT_EQ(s["radio"]["reboots_seen"], 2);
  EXPECT_EQ(s["radio"]["accounted"], true);
}

TEST(FirmwareRun, SequenceNumbersWrapTwiceWithoutFalseGaps) {
  const auto dir = scratch("wrap");
  const auto r = hil(kDir + "sequence_wrap.yaml --transport inproc --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  // From sequence 0, more than 2 · 65536 packets: the number went 65535 -> 0 twice.
  EXPECT_GT(s["radio"]["packets_sent"].get<uint64_t>(), 2u * 65536u);
  EXPECT_EQ(s["radio"]["packets_received"], s["radio"]["packets_sent"]);
  EXPECT_EQ(s["radio"]["sequence_gaps"], 0);
  EXPECT_EQ(s["radio"]["duplicates"], 0);
  EXPECT_EQ(s["radio"]["crc_rejected"], 0);
  EXPECT_EQ(s["radio"]["end_to_end"]["intervals_failed"], 0);
  EXPECT_GT(s["radio"]["end_to_end"]["intervals_checked"].get<int>(), 500);
  EXPECT_EQ(s["firmware_status"]["scan_period_us"], 1000);
}

// ---- bad firmware input: a clear error with file, line and field, exit 2, no output folder ----

struct BadFirmwareInput {
  const char* name;
  const char* text;       // appended to a valid scenario (lines 1 .. 6)
  const char* expected;   // part of the error message: "file:line: field"
};

class BadFirmwareInputTest : public ::testing::TestWithParam<BadFirmwareInput> {};

TEST_P(BadFirmwareInputTest, IsRejectedWithFileLineAndField) {
  const auto& p = GetParam();
  hil::test::expect_scenario_refused(std::string("fw-") + p.name,
                                     std::string("name: x\nduration_s: 2\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\n") + p.text,
                                     p.expected);
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, BadFirmwareInputTest,
    ::testing::Values(
        BadFirmwareInput{"unknown_command", "commands:\n  - {at_s: 1, command: launch}\n",
                         "9: commands[0].command: must be one of"},
        BadFirmwareInput{"out_of_order", "commands:\n  - {at_s: 1, command: stop}\n  - {at_s: 0.5, command: start}\n",
                         "10: commands[1].at_s: commands must be in time order"},
        BadFirmwareInput{"byte_too_big", "commands:\n  - {at_s: 1, command: raw, bytes: [1, 256]}\n",
                         "9: commands[0].bytes: bytes must be 0..255, got '256'"},
        BadFirmwareInput{"no_nvm_file", "firmware:\n  nvm: nosuch.bin\n",
                         "9: firmware.nvm: must be profile, corrupt, missing or an image file"},
        BadFirmwareInput{"typo", "firmware:\n  thermal_zeroin: true\n", "9: firmware.thermal_zeroin: unknown field"},
        BadFirmwareInput{"rate_zero", "commands:\n  - {at_s: 1, command: set_rate, value: 0}\n",
                         "9: commands[0].value: must be in [1, 1e+06], got 0"},
        BadFirmwareInput{"retries_fraction", "downlink:\n  retries: 2.5\n", "9: downlink.retries: must be a whole number"},
        BadFirmwareInput{"timeout_zero", "downlink:\n  ack_timeout_s: 0\n", "9: downlink.ack_timeout_s: must be in"},
        BadFirmwareInput{"downlink_typo", "downlink:\n  retry: 2\n", "9: downlink.retry: unknown field"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
