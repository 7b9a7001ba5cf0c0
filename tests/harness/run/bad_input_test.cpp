// Bad input to `hil run` and the files it reads: exit 2 with the file, the line and the field (or the
// option) named, before anything is run or written. Issue 12's cases, each one a test.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include "../run_helpers.hpp"
#include "hil/run/scenario.hpp"

namespace {

using hil::test::hil;
using hil::test::scratch;

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";
const std::string kDefault = "scenarios/rotation_60deg_1hz.yaml";
// Lines 1-7: name, duration_s, seed, motion, motion.kind, device, device.profile.
const std::string kStatic = "name: x\nduration_s: 0.5\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: paper\n";

// A folder for one test, with `files` written into it.
std::filesystem::path folder(const std::string& name, const std::vector<std::pair<std::string, std::string>>& files = {}) {
  const auto dir = scratch("bad-input-" + name);
  std::filesystem::create_directories(dir);
  for (const auto& [file, text] : files) std::ofstream(dir / file) << text;
  return dir;
}

// `hil run ARGS --out DIR/out` must exit 2, say `expected` on stderr and write no output folder.
void expect_refused(const std::string& args, const std::filesystem::path& dir, const std::string& expected) {
  const auto out = dir / "out";
  // timeout: a loader that blocks (a FIFO) must fail the test, not hang it.
  const auto r = hil(args + " --out " + out.string(), dir / "hil", "timeout 20");
  EXPECT_EQ(r.exit_code, 2) << args << "\nstderr: " << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\nexpected: " << expected << "\nstderr: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << "nothing is written for bad input";
}

// ---- 2: the command line's overrides obey the file's limits, and name the option ----

TEST(BadInput, DurationOverrideOutOfTheFilesRangeNamesTheOption) {
  const auto dir = folder("duration");
  for (const std::string bad : {"1e12", "inf", "nan", "1e-12", "86401", "0", "-1"}) {
    expect_refused(kDefault + " --duration " + bad, dir, "--duration: must be in [0.001, 86400] s, got " + bad);
  }
  expect_refused(kDefault + " --duration 4s", dir, "--duration: must be a number, got '4s'");
}

TEST(BadInput, QuantumOverrideOutOfTheFilesRangeNamesTheOption) {
  const auto dir = folder("quantum");
  for (const std::string bad : {"5000", "1e9", "0", "0.01", "inf"}) {
    expect_refused(kDefault + " --quantum-ms " + bad, dir, "--quantum-ms: must be in [0.1, 1000] ms, got " + bad);
  }
  expect_refused(kDefault + " --quantum-ms 0.15", dir, "--quantum-ms: must be a multiple of the profile's analog step");
}

TEST(BadInput, SeedOverrideMustBeADecimalIntegerThatFitsInSixtyFourBits) {
  const auto dir = folder("seed");
  for (const std::string bad : {"-1", "18446744073709551616", "99999999999999999999999", "1.5", "1e3", "0x10", "+1", "one"}) {
    expect_refused(kDefault + " --seed " + bad, dir, "--seed: must be a non-negative integer");
  }
  const auto out = dir / "max";
  const auto r = hil(kDefault + " --transport inproc --duration 0.01 --seed 18446744073709551615 --out " + out.string(), dir / "max");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(hil::test::summary(out)["seed"].get<uint64_t>(), 18446744073709551615u);
}

TEST(BadInput, SeedInTheFileMustBeADecimalIntegerThatFitsInSixtyFourBits) {
  for (const std::string bad : {"18446744073709551616", "1.5", "1e3", "0x10", "-3"}) {
    std::string text = kStatic;
    text.replace(text.find("seed: 1"), 7, "seed: " + bad);
    const auto dir = folder("file-seed", {{"s.yaml", text}});
    expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":3: seed: must be a non-negative integer");
  }
}

TEST(BadInput, CalibrateAndCharacterizeSeedsAreCheckedToo) {
  const auto dir = folder("other-seeds");
  for (const std::string command : {"calibrate", "characterize"}) {
    const auto r = hil::test::hil_command(command + " --seed -1 --out " + (dir / command).string(), dir / (command + "-log"),
                                          "timeout 20");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("--seed: must be a non-negative integer"), std::string::npos) << command << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / command));
  }
}

TEST(BadInput, ADurationBelowOneAnalogStepIsRefusedInTheFile) {
  std::string text = kStatic;
  text.replace(text.find("duration_s: 0.5"), 15, "duration_s: 0.00005");
  const auto dir = folder("short", {{"s.yaml", text}});
  expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":2: duration_s: must be in [0.001, 86400] s");
  expect_refused(kDefault + " --duration 0.00005", dir, "--duration: must be in [0.001, 86400] s, got 0.00005");
}

TEST(BadInput, ADurationShorterThanTheQuantumRunsOneShorterQuantum) {
  const auto dir = folder("shorter-than-quantum");
  const auto out = dir / "run";
  const auto r = hil(kDefault + " --transport inproc --duration 0.02 --out " + out.string(), out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = hil::test::summary(out);
  EXPECT_DOUBLE_EQ(s["device_time_s"].get<double>(), 0.02);
  EXPECT_GT(hil::test::line_count(out / "truth.csv"), 10u);
}

// ---- 5: the name is used as a folder name, so it must be one ----

TEST(BadInput, UnsafeScenarioNamesAreRefused) {
  for (const std::string bad : {"\"../../x\"", "/tmp/abs", "\"\"", "\"a b\"", ".hidden", "a/b", "\"-x\""}) {
    std::string text = kStatic;
    text.replace(0, 7, "name: " + bad);
    const auto dir = folder("name", {{"s.yaml", text}});
    expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":1: name: must be");
  }
  std::string long_name = kStatic;
  long_name.replace(0, 7, "name: " + std::string(129, 'a'));
  const auto dir = folder("long-name", {{"s.yaml", long_name}});
  expect_refused((dir / "s.yaml").string(), dir, ":1: name: must be");
}

// ---- 7: only regular files are opened; duplicate and non-text keys are refused ----

TEST(BadInput, ADirectoryAsTheScenarioIsBadInputNamingIt) {
  const auto dir = folder("dir-scenario");
  std::filesystem::create_directories(dir / "s.yaml");
  expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":0: (file): is a directory, not a file");
}

TEST(BadInput, AFifoAsTheScenarioIsRefusedWithoutBlocking) {
  const auto dir = folder("fifo-scenario");
  ASSERT_EQ(::mkfifo((dir / "s.yaml").c_str(), 0600), 0);
  expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":0: (file): is not a regular file");
}

TEST(BadInput, ADirectoryAsProfileLayoutOrCalibrationNamesTheScenariosLine) {
  const std::string prefix = "name: x\nduration_s: 0.5\nseed: 1\nmotion:\n  kind: static\ndevice:\n";
  struct Case {
    std::string text, expected;
  };
  for (const auto& c : {Case{prefix + "  profile: p.yaml\n", ":7: device.profile: "},
                        Case{prefix + "  profile: paper\n  board_layout: p.yaml\n", ":8: device.board_layout: "},
                        Case{prefix + "  profile: paper\nreconstruction:\n  calibration: p.yaml\n", ":9: reconstruction.calibration: "},
                        Case{prefix + "  profile: paper\nfirmware:\n  nvm: p.yaml\n", ":9: firmware.nvm: "}}) {
    const auto dir = folder("dir-refs", {{"s.yaml", c.text}});
    std::filesystem::create_directories(dir / "p.yaml");
    expect_refused((dir / "s.yaml").string(), dir,
                   (dir / "s.yaml").string() + c.expected + (dir / "p.yaml").string() + " is a directory, not a file");
  }
}

TEST(BadInput, AFifoAsCalibrationFileIsRefusedWithoutBlocking) {
  const auto dir = folder("fifo-calibration", {{"s.yaml", kStatic + "reconstruction:\n  calibration: c.json\n"}});
  ASSERT_EQ(::mkfifo((dir / "c.json").c_str(), 0600), 0);
  expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":9: reconstruction.calibration: ");
}

TEST(BadInput, ADirectoryAsCampaignSpecOrRowScenarioIsBadInputNamingIt) {
  const auto dir = folder("dir-campaign", {{"spec.yaml", "name: c\nseed: 1\ntrials: 1\nrows:\n  - {name: r, scenario: d.yaml}\n"}});
  std::filesystem::create_directories(dir / "d.yaml");
  auto r = hil::test::hil_command("campaign " + (dir / "spec.yaml").string() + " --out " + (dir / "out").string(), dir / "c1");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "spec.yaml").string() + ":5: rows[0].scenario: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  r = hil::test::hil_command("campaign " + (dir / "d.yaml").string() + " --out " + (dir / "out").string(), dir / "c2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "d.yaml").string() + ":0: (file): is a directory"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(BadInput, ANonTextKeyIsBadInputWithItsLine) {
  const auto dir = folder("key", {{"s.yaml", kStatic + "[a, b]: 1\n"}});
  expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":8: (key): must be a text");
}

TEST(BadInput, ADuplicateKeyIsRefusedAtTheSecond) {
  // yaml-cpp keeps the first: the out-of-range second value would be silently ignored.
  auto dir = folder("dup", {{"s.yaml", kStatic + "duration_s: 1e9\n"}});
  expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":8: duration_s: duplicate key (first at line 2)");
  // A filter the analog step cannot carry (fc above 1/100 of the step rate) is refused with the profile,
  // not by the device node mid-run.
  std::string paper = hil::test::read_file(kProfiles / "paper.yaml");
  const auto cutoff = paper.find("cutoff_hz:");
  ASSERT_NE(cutoff, std::string::npos);
  paper.replace(cutoff, paper.find('\n', cutoff) - cutoff, "cutoff_hz: 200");
  dir = folder("fast-filter", {{"s.yaml", "name: x\nduration_s: 0.5\nseed: 1\nmotion:\n  kind: static\ndevice:\n  profile: p.yaml\n"},
                               {"p.yaml", paper}});
  expect_refused((dir / "s.yaml").string(), dir, "p.yaml:");
  expect_refused((dir / "s.yaml").string(), dir, "filter_cutoff_hz");
  dir = folder("dup-nested", {{"s.yaml", kStatic + "  profile: worn\n"}});
  expect_refused((dir / "s.yaml").string(), dir, ":8: device.profile: duplicate key (first at line 7)");
  dir = folder("dup-list", {{"s.yaml", kStatic + "commands:\n  - {at_s: 1, command: start, at_s: 2}\n"}});
  expect_refused((dir / "s.yaml").string(), dir, ":9: commands[0].at_s: duplicate key (first at line 9)");
}

TEST(BadInput, ADuplicateKeyInAProfileIsRefused) {
  std::ifstream in(kProfiles / "paper.yaml");
  std::stringstream text;
  text << in.rdbuf() << "supply_v: 99\n";
  const auto dir = folder("dup-profile", {{"p.yaml", text.str()}});
  try {
    hil::harness::load_profile(dir / "p.yaml");
    FAIL() << "accepted a duplicate key";
  } catch (const hil::harness::ConfigError& e) {
    EXPECT_EQ(e.field(), "supply_v");
    EXPECT_NE(std::string(e.what()).find("duplicate key"), std::string::npos) << e.what();
  }
}

// ---- 8: messages that name the right line and say what is expected ----

TEST(BadInput, AQuantumOffTheAnalogStepNamesTheQuantumsLine) {
  const auto dir = folder("quantum-line", {{"s.yaml", kStatic + "quantum_ms: 0.15\n"}});
  expect_refused((dir / "s.yaml").string(), dir,
                 (dir / "s.yaml").string() + ":8: quantum_ms: must be a multiple of the profile's analog step");
}

TEST(BadInput, ABooleanFieldSaysWhatItExpects) {
  auto dir = folder("servo-maybe", {{"s.yaml", kStatic + "rig:\n  servo: maybe\n"}});
  expect_refused((dir / "s.yaml").string(), dir, ":9: rig.servo: must be on, off, true or false, got 'maybe'");
  dir = folder("zeroing-maybe", {{"s.yaml", kStatic + "firmware:\n  thermal_zeroing: 2\n"}});
  expect_refused((dir / "s.yaml").string(), dir, ":9: firmware.thermal_zeroing: must be on, off, true or false, got '2'");
}

TEST(BadInput, NonScalarValuesWhereTextOrNumbersAreExpectedNameTheField) {
  auto dir = folder("nvm-list", {{"s.yaml", kStatic + "firmware:\n  nvm: [1, 2]\n"}});
  expect_refused((dir / "s.yaml").string(), dir, ":9: firmware.nvm: must be a text");
  dir = folder("layout-size", {{"s.yaml", kStatic + "  board_layout: b.yaml\n"},
                               {"b.yaml", "name: b\nsize_mm: [40, fifty, 1]\nsensors: []\n"}});
  expect_refused((dir / "s.yaml").string(), dir, (dir / "b.yaml").string() + ":2: size_mm: must be [x, y, z] in mm");
}

TEST(BadInput, StartTimeIsAcceptedOnEveryKindAsTheDocsSay) {
  const auto dir = folder("start-static", {{"s.yaml", kStatic.substr(0, kStatic.find("device:")) + "  start_time_s: 1\n" +
                                                          kStatic.substr(kStatic.find("device:"))}});
  const auto s = hil::harness::load_scenario(dir / "s.yaml", kProfiles);
  EXPECT_EQ(s.rig.law().start_time_s(), 1.0);
}

// ---- 9: the rig cache is checked before the run ----

TEST(BadInput, ARigCacheThatIsAFileOrUnderAFileIsRefusedBeforeTheRun) {
  const auto dir = folder("rig-cache", {{"f", "not a folder"}});
  expect_refused(kDefault + " --rig-cache " + (dir / "f").string(), dir, "--rig-cache: ");
  expect_refused(kDefault + " --rig-cache " + (dir / "f" / "sub").string(), dir, "--rig-cache: ");
}

TEST(BadInput, AReadOnlyRigCacheIsRefusedBeforeTheRun) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  const auto dir = folder("rig-cache-ro");
  std::filesystem::create_directories(dir / "ro");
  std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  expect_refused(kDefault + " --rig-cache " + (dir / "ro").string(), dir, "--rig-cache: ");
  expect_refused(kDefault + " --rig-cache " + (dir / "ro" / "new").string(), dir, "--rig-cache: ");
  std::filesystem::permissions(dir / "ro", std::filesystem::perms::owner_all);
}

TEST(BadInput, ARigCacheThatDoesNotExistYetIsCreated) {
  const auto dir = folder("rig-cache-new");
  const auto out = dir / "run";
  const auto r = hil("scenarios/bench_translation_0p5m_1hz.yaml --transport inproc --duration 0.05 --rig-cache " +
                         (dir / "a" / "b").string() + " --out " + out.string(),
                     out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::is_directory(dir / "a" / "b"));
}


// ---- issue 16: a fault the harness cannot apply is bad input (docs/fault-injection.md) ----

TEST(BadInput, FaultsNameTheFileTheLineAndTheField) {
  // kStatic's 7 lines, then faults: at 8 and the entry at 9.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{kind: sensor_melts, target: gyro_y, start_s: 0.1}", "faults[0].kind: unknown fault kind 'sensor_melts'"},
      {"{kind: sensor_stuck_at, target: gyro_w, start_s: 0.1, value: 1}",
       "faults[0].target: no accelerometer or gyroscope channel 'gyro_w' in profile paper"},
      {"{kind: radio_fade, target: uplink, start_s: 0.5}", "faults[0].start_s: must be inside the run (before its end at 0.5 s)"},
      {"{kind: sensor_stuck_at, target: gyro_y, start_s: 0.1}", "faults[0].value: required field is missing"},
      {"{kind: sensor_stuck_at, target: gyro_y, start_s: 0.1, value: 1, bit: 3}", "faults[0].bit: kind sensor_stuck_at takes no bit"},
      {"{kind: radio_fade, target: uplink, start_s: 0.1, period_s: 0.1, duty: 2}", "faults[0].duty: must be in (0, 1], got 2"},
      {"{kind: nvm_bit_flip, target: nvm, start_s: 0.1, bit: 0, offset: -4}", "faults[0].offset: must be a byte offset"},
  };
  for (const auto& [entry, expected] : cases) {
    const auto dir = folder("fault", {{"s.yaml", kStatic + "faults:\n  - " + entry + "\n"}});
    expect_refused((dir / "s.yaml").string(), dir, (dir / "s.yaml").string() + ":9: " + expected);
  }
}

TEST(BadInput, FaultOptionNamesTheOptionAndTheField) {
  const auto dir = folder("fault-option");
  expect_refused(kDefault + " --fault kind=sensor_stuck_at,target=gyro_y,start_s=1", dir,
                 "--fault 'kind=sensor_stuck_at,target=gyro_y,start_s=1': value: required field is missing");
  expect_refused(kDefault + " --fault kind=radio_fade,target=uplink,start_s=5", dir,
                 "--fault 'kind=radio_fade,target=uplink,start_s=5': start_s: must be inside the run (before its end at 4 s)");
  expect_refused(kDefault + " --duration 1 --fault kind=radio_fade,target=uplink,start_s=2", dir, "start_s: must be inside the run");
  expect_refused(kDefault + " --fault gyro_y", dir, "--fault 'gyro_y': expected KEY=VALUE items");
  expect_refused(kDefault + " --fault kind=thermal_open,target=temp,start_s=1,value=3", dir, "value: kind thermal_open takes no value");
}

}  // namespace
