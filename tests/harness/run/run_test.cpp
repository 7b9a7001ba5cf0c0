// `hil run` end to end, over real processes: packet counts, tracking, determinism across transports,
// the golden radio hash, bad input, and nodes that crash or hang.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../run_helpers.hpp"

namespace {

using hil::test::hil;
using hil::test::scratch;
using hil::test::summary;

const std::string kDefault = "scenarios/rotation_60deg_1hz.yaml";

// The firmware regression: the default scenario's golden (tests/golden/, docs/testing.md "Golden runs"),
// whose radio stream's SHA-256 is that of radio.bin for seed 1. A change here is a change of what the
// firmware transmits: review it with hil diff, then bless the goldens (scripts/bless-goldens.sh).
std::string golden_radio_sha256() {
  const auto golden = nlohmann::json::parse(hil::test::read_file(std::filesystem::path(HIL_SOURCE_DIR) / "tests/golden/rotation_60deg_1hz.json"));
  return golden["streams"]["radio"]["sha256"].get<std::string>();
}

TEST(Run, DefaultScenarioOverIpcDeliversEveryPacketAndTracksTheRate) {
  const auto dir = scratch("e2e");
  const auto r = hil(kDefault + " --transport ipc --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["scenario"], "rotation_60deg_1hz");
  EXPECT_EQ(s["seed"], 1);
  EXPECT_EQ(s["transport"], "ipc");
  EXPECT_DOUBLE_EQ(s["device_time_s"].get<double>(), 4.0);
  EXPECT_GT(s["realtime_factor"].get<double>(), 0.0);
  const auto& radio = s["radio"];
  // The boot marker, then 200 Hz scans, 4 per sample packet, one status packet per second: 4 s give
  // 1 + 199 + 4 packets (the first scan completes at 5 ms, the 800th at 4.000 s falls after the last quantum).
  EXPECT_GE(radio["packets_sent"].get<int>(), 201);
  EXPECT_LE(radio["packets_sent"].get<int>(), 205);
  EXPECT_EQ(radio["packets_received"], radio["packets_sent"]);
  EXPECT_EQ(radio["crc_rejected"], 0);
  EXPECT_EQ(radio["sequence_gaps"], 0);
  EXPECT_EQ(radio["accounted"], true);
  EXPECT_EQ(radio["bytes_received"], radio["bytes_sent"]);
  EXPECT_EQ(std::filesystem::file_size(dir / "radio.bin"), radio["bytes_sent"].get<uint64_t>());
  EXPECT_EQ(s["device"]["adc_overruns"], 0);
  EXPECT_EQ(s["device"]["modem_overflow_bytes"], 0);
  // The paper profile's noise and ranges raise no plausibility fault, and the profile's NVM image is valid.
  EXPECT_EQ(s["status_stream"]["fault_flags_seen"], 0) << s["status_stream"].dump();
  EXPECT_EQ(s["radio"]["end_to_end"]["intervals_failed"], 0);

  // The decoded gyro tracks the imposed rate, delayed by the filter's group delay: peak π·A·f = 188.5 deg/s.
  bool found = false;
  for (const auto& c : s["channels"]) {
    if (c["name"] != "gyro_z") continue;
    found = true;
    EXPECT_NEAR(c["max"].get<double>(), 188.5, 2.0);
    EXPECT_LT(c["rms_error"].get<double>(), 1.0);   // noise 0.1 deg/s, LSB 0.18 deg/s, lag approximation
    EXPECT_LT(c["max_error"].get<double>(), 3.0);
    EXPECT_GT(c["compared_samples"].get<int>(), 700);
  }
  EXPECT_TRUE(found);
  // CSVs: a header row with units, then one row per scan / per truth sample (1 kHz).
  const std::string samples = hil::test::read_file(dir / "samples.csv");
  EXPECT_EQ(samples.substr(0, samples.find('\n')).find("gyro_z_deg_s") != std::string::npos, true);
  EXPECT_GE(hil::test::line_count(dir / "samples.csv"), 790u);
  EXPECT_EQ(hil::test::line_count(dir / "truth.csv"), 4002u);
  EXPECT_NE(r.out.find("gyro_z"), std::string::npos) << "the result table is printed";
}

TEST(Run, SameSeedGivesTheSameBitsOnEveryTransport) {
  std::string first_sha, first_samples;
  int run = 0;
  for (const std::string transport : {"inproc", "ipc", "tcp", "ipc"}) {
    const auto dir = scratch("det-" + transport + std::to_string(run++));
    const auto r = hil(kDefault + " --transport " + transport + " --out " + dir.string(), dir);
    ASSERT_EQ(r.exit_code, 0) << transport << ": " << r.err;
    const std::string sha = hil::test::sha256_of(dir / "radio.bin");
    const std::string samples = hil::test::read_file(dir / "samples.csv");
    EXPECT_EQ(sha, summary(dir)["radio"]["radio_bin_sha256"]);
    if (first_sha.empty()) {
      first_sha = sha;
      first_samples = samples;
    }
    EXPECT_EQ(sha, first_sha) << transport;
    EXPECT_TRUE(samples == first_samples) << transport << ": samples.csv differs";
  }
}

TEST(Run, TheQuantumDoesNotChangeTheBits) {
  const auto a = scratch("q10"), b = scratch("q50"), c = scratch("q100");
  ASSERT_EQ(hil(kDefault + " --transport inproc --quantum-ms 10 --out " + a.string(), a).exit_code, 0);
  ASSERT_EQ(hil(kDefault + " --transport inproc --quantum-ms 50 --out " + b.string(), b).exit_code, 0);
  ASSERT_EQ(hil(kDefault + " --transport ipc --quantum-ms 100 --out " + c.string(), c).exit_code, 0);
  EXPECT_EQ(hil::test::sha256_of(a / "radio.bin"), hil::test::sha256_of(b / "radio.bin"));
  EXPECT_EQ(hil::test::sha256_of(a / "radio.bin"), hil::test::sha256_of(c / "radio.bin"));
  EXPECT_TRUE(hil::test::read_file(a / "truth.csv") == hil::test::read_file(c / "truth.csv"));
}

TEST(Run, NoPlotsWritesTheSameDataFilesWithoutThePlots) {
  const auto plotted = scratch("plotted"), bare = scratch("no-plots");
  ASSERT_EQ(hil(kDefault + " --transport inproc --out " + plotted.string(), plotted).exit_code, 0);
  ASSERT_EQ(hil(kDefault + " --transport inproc --no-plots --out " + bare.string(), bare).exit_code, 0);
  for (const char* plot : {"channels.svg", "pose.svg", "pose.png"}) EXPECT_FALSE(std::filesystem::exists(bare / plot)) << plot;
  EXPECT_TRUE(std::filesystem::exists(plotted / "pose.svg"));
  for (const char* data : {"truth.csv", "samples.csv", "pose.csv", "radio.bin", "radio.pcapng"}) {
    EXPECT_TRUE(hil::test::read_file(plotted / data) == hil::test::read_file(bare / data)) << data;
  }
  auto a = summary(plotted)["pose"], b = summary(bare)["pose"];
  a.erase("png");
  EXPECT_EQ(a, b);
}

TEST(Run, AnotherSeedChangesTheNoise) {
  const auto a = scratch("seed1"), b = scratch("seed2");
  ASSERT_EQ(hil(kDefault + " --transport inproc --seed 1 --out " + a.string(), a).exit_code, 0);
  ASSERT_EQ(hil(kDefault + " --transport inproc --seed 2 --out " + b.string(), b).exit_code, 0);
  EXPECT_NE(hil::test::sha256_of(a / "radio.bin"), hil::test::sha256_of(b / "radio.bin"));
  EXPECT_EQ(summary(b)["seed"], 2);
}

TEST(Run, GoldenRadioHashOfTheDefaultScenario) {
  const auto dir = scratch("golden");
  ASSERT_EQ(hil(kDefault + " --transport inproc --out " + dir.string(), dir).exit_code, 0);
  EXPECT_EQ(hil::test::sha256_of(dir / "radio.bin"), golden_radio_sha256())
      << "the firmware's radio output changed: if the change is intended, review it (hil diff) and bless "
         "the goldens (scripts/bless-goldens.sh)";
  // The same run judged by the golden mechanism: every stream, every device second.
  const auto golden_dir = scratch("golden-compare");
  const auto r = hil(kDefault + " --transport inproc --golden tests/golden --out " + golden_dir.string(), golden_dir);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(summary(golden_dir)["golden"]["matches"], true);
}

// ---- bad input: a clear error with file, line and field, exit 2, no output folder ----

struct BadScenario {
  const char* name;
  const char* text;
  const char* expected;  // part of the error message: "file:line: field"
};

class BadScenarioTest : public ::testing::TestWithParam<BadScenario> {};

TEST_P(BadScenarioTest, IsRejectedWithFileLineAndField) {
  const auto& p = GetParam();
  hil::test::expect_scenario_refused(p.name, p.text, p.expected);
}

constexpr const char* kTail = "environment:\n  temperature_c: 25\ndevice:\n  profile: paper\n";

INSTANTIATE_TEST_SUITE_P(
    Scenarios, BadScenarioTest,
    ::testing::Values(
        BadScenario{"negative_amplitude",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: rotation\n  axis: z\n  amplitude_deg: -60\n"
                    "  frequency_hz: 1\nenvironment:\n  temperature_c: 25\ndevice:\n  profile: paper\n",
                    "7: motion.amplitude_deg: must be in [0, 360], got -60"},
        BadScenario{"unknown_axis",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: rotation\n  axis: w\n  amplitude_deg: 60\n"
                    "  frequency_hz: 1\nenvironment:\n  temperature_c: 25\ndevice:\n  profile: paper\n",
                    "6: motion.axis: must be one of x, y, z, got 'w'"},
        BadScenario{"typo_field",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: static\n  frequncy_hz: 1\nenvironment:\n"
                    "  temperature_c: 25\ndevice:\n  profile: paper\n",
                    "6: motion.frequncy_hz: unknown field"},
        BadScenario{"missing_duration", "name: x\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\n",
                    "1: duration_s: required field is missing"},
        BadScenario{"not_a_number",
                    "name: x\nduration_s: four\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\n",
                    "2: duration_s: must be a number, got 'four'"},
        BadScenario{"bad_syntax", "name: x\nduration_s: [4\nseed: 1\n", ""},
        BadScenario{"unknown_profile",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: nosuch\n",
                    "7: device.profile: no profile 'nosuch'"},
        BadScenario{"oven_too_hot",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: static\nenvironment:\n  oven:\n    stages:\n"
                    "      - {kind: ramp, target_c: 250}\ndevice:\n  profile: paper\n",
                    "9: environment.oven.stages[0].target_c: must be in [-40, 100], got 250"},
        BadScenario{"oven_beyond_its_range",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: static\nenvironment:\n  oven:\n    stages:\n"
                    "      - {kind: ramp, target_c: 80}\ndevice:\n  profile: paper\n",
                    "7: environment.oven: oven.stages[0].target_c: must be within the oven's [0, 70] °C, got 80"},
        BadScenario{"locomotion_beyond_its_task",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: locomotion\n  task: sit_to_stand\n"
                    "  duration_s: 3\ndevice:\n  profile: paper\n",
                    "7: motion.duration_s: must be in [0.9, 2], got 3"},
        BadScenario{"fractional_periods",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: rotation\n  axis: z\n  amplitude_deg: 60\n"
                    "  frequency_hz: 1\n  periods: 1.5\ndevice:\n  profile: paper\n",
                    "9: motion.periods: must be a whole number, got 1.5"},
        BadScenario{"unknown_shape",
                    "name: x\nduration_s: 4\nseed: 1\nmotion:\n  kind: rotation\n  axis: z\n  shape: square\n"
                    "  amplitude_deg: 60\n  frequency_hz: 1\ndevice:\n  profile: paper\n",
                    "7: motion.shape: must be one of cycloidal, minimum_jerk, one_minus_cos, sine, got 'square'"},
        BadScenario{"negative_seed", "name: x\nduration_s: 4\nseed: -3\nmotion:\n  kind: static\ndevice:\n  profile: paper\n",
                    "3: seed: must be a non-negative integer"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Run, ExistingOutputFolderIsNotOverwrittenWithoutForce) {
  const auto dir = scratch("exists");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "precious";
  const auto r = hil(kDefault + " --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exists"), std::string::npos) << r.err;
  EXPECT_EQ(hil::test::read_file(dir / "keep.txt"), "precious");
}

TEST(Run, BadCommandLineExitsTwo) {
  const auto dir = scratch("badcli");
  EXPECT_EQ(hil(kDefault + " --transport carrier-pigeon", dir).exit_code, 2);
  EXPECT_EQ(hil(kDefault + " --inject-node-fault firmware:melt@1", dir).exit_code, 2);
  EXPECT_EQ(hil(kDefault + " --transport inproc --inject-node-fault firmware:crash@1", dir).exit_code, 2);
}

TEST(Run, AHugeNameIsRefusedAtOnceWithAShortMessage) {
  // A one-megabyte scenario name once made a one-megabyte plot title that rsvg-convert took minutes and
  // 3 GB over. Names are now checked (they name the run's folder), and the refusal quotes only its start.
  const auto dir = scratch("huge-name");
  std::filesystem::create_directories(dir.parent_path());
  const auto scenario = dir.parent_path() / "huge-name.yaml";
  {
    std::istringstream in(hil::test::read_file(std::filesystem::path(HIL_SOURCE_DIR) / kDefault));
    std::ofstream out(scenario);
    for (std::string line; std::getline(in, line);) {
      out << (line.rfind("name:", 0) == 0 ? "name: " + std::string(1 << 20, 'n') : line) << "\n";
    }
  }
  const auto r = hil(scenario.string() + " --duration 1 --out " + dir.string(), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err.substr(0, 2000);
  EXPECT_LT(r.err.size(), 1000u);
  EXPECT_NE(r.err.find(scenario.string() + ":"), std::string::npos) << r.err.substr(0, 2000);
  EXPECT_NE(r.err.find("(1048576 characters)"), std::string::npos) << r.err.substr(0, 2000);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(Run, AMotionBeyondASensorsRangeIsCountedAndSaid) {
  // ±5° at 20 Hz peaks near 630 deg/s, beyond the gyroscopes' ±300 deg/s: gyro_z's sensor clamps the rate
  // on each swing. Only that chain is counted, and the warning names it with its range.
  const auto dir = scratch("over-range");
  const auto file = dir.string() + ".yaml";
  std::ofstream(file) << "name: fast_swing\nduration_s: 1\nseed: 3\nmotion:\n  kind: rotation\n  axis: z\n"
                         "  amplitude_deg: 5\n  frequency_hz: 20\ndevice:\n  profile: paper\n";
  const auto r = hil(file + " --no-plots --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  const auto& over = s["device"]["over_range_by_channel"];
  ASSERT_EQ(over.size(), 7u);
  for (size_t i = 0; i < 7; ++i) {
    if (i == 5) {  // gyro_z, in profile order
      EXPECT_GT(over[i].get<uint64_t>(), 500u);
      EXPECT_LT(over[i].get<uint64_t>(), s["device"]["analog_steps"].get<uint64_t>() / 2);
    } else {
      EXPECT_EQ(over[i], 0) << i;
    }
  }
  ASSERT_TRUE(s.contains("warnings"));
  ASSERT_EQ(s["warnings"].size(), 1u) << s["warnings"].dump();
  const std::string warning = s["warnings"][0];
  EXPECT_EQ(warning.find("gyro_z: input beyond the sensor's measuring range [-300, 300] deg/s in "), 0u) << warning;
  EXPECT_NE(r.out.find("warning: gyro_z: input beyond"), std::string::npos) << r.out;

  // The default scenario stays within every range and rail.
  const auto plain = scratch("within-range");
  ASSERT_EQ(hil(kDefault + " --duration 1 --no-plots --out " + plain.string(), plain).exit_code, 0);
  const auto d = summary(plain);
  EXPECT_EQ(d["device"]["over_range_by_channel"], nlohmann::json(std::vector<int>(7, 0)));
  EXPECT_EQ(d["device"]["saturated_by_channel"], nlohmann::json(std::vector<int>(7, 0)));
  EXPECT_FALSE(d.contains("warnings")) << d["warnings"].dump();
}

TEST(Run, APlotThatCannotBeMadeIsAWarningNotAFailure) {
  // An rsvg-convert that fails (first on PATH): the run ends ok, and each missing PNG is said, with the
  // tool and the file, in summary.json and on stdout. (Its time and memory bounds: ChildProcess tests.)
  const auto dir = scratch("plot-fails");
  const auto bin = dir.parent_path() / "failing-rsvg";
  std::filesystem::create_directories(bin);
  {
    std::ofstream tool(bin / "rsvg-convert");
    tool << "#!/bin/sh\necho 'cannot draw' >&2\nexit 1\n";
  }
  std::filesystem::permissions(bin / "rsvg-convert", std::filesystem::perms::owner_all);
  const auto r = hil(kDefault + " --duration 1 --out " + dir.string(), dir, "PATH=" + bin.string() + ":$PATH");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_TRUE(std::filesystem::exists(dir / "pose.svg"));
  EXPECT_FALSE(std::filesystem::exists(dir / "pose.png"));
  ASSERT_TRUE(s.contains("warnings")) << s.dump(2).substr(0, 2000);
  const std::string warning = s["warnings"][0];
  EXPECT_NE(warning.find("pose.png not written: rsvg-convert converting pose.svg to PNG"), std::string::npos) << warning;
  EXPECT_NE(r.out.find("warning: pose.png not written"), std::string::npos) << r.out;
}

TEST(Run, AFullDiskFailsAtOnceNamingTheFile) {
  // 120 device seconds write megabytes of truth; with 256 KiB free the run must stop at the first failed
  // write, naming the file, not simulate everything first (and leave no partial folder behind).
  const auto disk = scratch("run-disk");
  const hil::test::SmallDisk small(disk);
  if (!small.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  small.leave(256 * 1024);
  const auto out = disk / "run";
  const auto r = hil(kDefault + " --duration 120 --transport inproc --out " + out.string(), scratch("run-disk-log"));
  small.unfill();
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("failed (disk full?)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(disk.string() + "/"), std::string::npos) << "names the file: " << r.err;
  EXPECT_LT(r.wall_s, 10.0) << "it simulated on after the disk was full";
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const auto& entry : std::filesystem::directory_iterator(disk)) {
    EXPECT_EQ(entry.path().filename().string().find("partial"), std::string::npos) << "left behind: " << entry.path();
  }
}

// ---- supervision: a node that dies or stops answering is named, with its virtual time; never a hang ----

TEST(Run, CrashedFirmwareIsReportedByNameAndTime) {
  const auto dir = scratch("crash");
  const auto r = hil(kDefault + " --transport ipc --quantum-ms 10 --inject-node-fault firmware:crash@1.5 --out " +
                         dir.string(), dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("node 'firmware'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("signal 6"), std::string::npos) << r.err;
  // It crashed in the quantum ending at 1.50 s, having completed the one ending at 1.49 s.
  EXPECT_NE(r.err.find("at virtual time 1.49"), std::string::npos) << r.err;
  EXPECT_LT(r.wall_s, 15.0);
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["error"]["node"], "firmware");
  EXPECT_NEAR(s["error"]["t_s"].get<double>(), 1.5, 0.011);
  // What came before the crash is kept, whole.
  EXPECT_GT(s["radio"]["packets_received"].get<int>(), 50);
}

TEST(Run, CtrlCEndsTheRunWithEverythingSoFarKept) {
  const auto dir = scratch("interrupt");
  const auto r = hil(kDefault + " --duration 3600 --quantum-ms 10 --out " + dir.string(), dir,
                     "timeout --preserve-status -s INT 2");
  EXPECT_EQ(r.exit_code, 130) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_GT(s["device_time_s"].get<double>(), 0.0);
  EXPECT_LT(s["device_time_s"].get<double>(), 3600.0);
  EXPECT_EQ(s["radio"]["accounted"], true);
  EXPECT_EQ(s["radio"]["packets_received"], s["radio"]["packets_sent"]);
}

TEST(Run, HungDeviceIsReportedWithinTheTimeout) {
  for (const std::string transport : {"tcp", "inproc"}) {
    const auto dir = scratch("hang-" + transport);
    const auto r = hil(kDefault + " --transport " + transport + " --quantum-ms 10" +
                           " --inject-node-fault device:hang@0.5 --node-timeout-s 1 --out " + dir.string(),
                       dir);
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("node 'device' did not answer within 1 s"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("virtual time 0.49"), std::string::npos) << r.err;
    EXPECT_LT(r.wall_s, 10.0) << transport;
  }
}

}  // namespace
