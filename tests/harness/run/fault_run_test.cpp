// Faults in whole runs (`hil run` as a user runs it): the radio channel's faults in their windows, the node
// faults of `faults:` as --inject-node-fault, summary.json's `faults`, and the node-applied layers confirmed.
#include <gtest/gtest.h>

#include "../run_helpers.hpp"

namespace {

using hil::test::hil;
using hil::test::scratch;
using hil::test::summary;

const std::string kStatic = "scenarios/static_level.yaml --duration 2";
// Bit errors on the uplink in [0.4, 0.8) s, and a fade of it in [1.2, 1.4) s.
const std::string kRadioFaults = " --fault kind=radio_bit_errors,target=uplink,start_s=0.4,duration_s=0.4,value=0.002"
                                 " --fault kind=radio_fade,target=uplink,start_s=1.2,duration_s=0.2";

TEST(FaultRun, RadioFaultsActOnlyInsideTheirWindowsAndAreConfirmed) {
  const auto dir = scratch("fault-radio");
  const auto r = hil(kStatic + kRadioFaults + " --transport inproc --quiet --out " + dir.string(), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "ok");
  ASSERT_EQ(s["faults"].size(), 2u);
  const auto& flips = s["faults"][0];
  EXPECT_EQ(flips["kind"], "radio_bit_errors");
  EXPECT_EQ(flips["applier"], "radio channel");
  EXPECT_EQ(flips["applied"]["t_s"], 0.4);
  EXPECT_EQ(flips["applied"]["location"], "uplink channel");
  EXPECT_EQ(flips["ended"]["t_s"], 0.8);
  EXPECT_EQ(flips["ended"]["activations"], 1);
  const auto& fade = s["faults"][1];
  EXPECT_EQ(fade["applied"]["t_s"], 1.2);
  EXPECT_EQ(fade["ended"]["t_s"], 1.4);

  // The channel's truth: every flipped bit and every dropped byte is the faults', inside their windows.
  const auto& up = s["radio_channel"]["uplink"];
  ASSERT_EQ(up["faults"].size(), 2u);
  const auto& flip_truth = up["faults"][0];
  const auto& fade_truth = up["faults"][1];
  EXPECT_GT(flip_truth["bits_flipped"].get<uint64_t>(), 0u);
  EXPECT_EQ(up["truth"]["bits_flipped"], flip_truth["bits_flipped"]);
  EXPECT_GE(flip_truth["first_effect_s"].get<double>(), 0.4);
  EXPECT_LT(flip_truth["last_effect_s"].get<double>(), 0.8);
  EXPECT_GT(fade_truth["bytes_dropped"].get<uint64_t>(), 0u);
  EXPECT_EQ(up["truth"]["bytes_dropped"], fade_truth["bytes_dropped"]);
  EXPECT_GE(fade_truth["first_effect_s"].get<double>(), 1.2);
  EXPECT_LT(fade_truth["last_effect_s"].get<double>(), 1.4);
  EXPECT_EQ(up["truth"]["balanced"], true);
  // The receiver saw it, and agrees with the channel packet by packet.
  EXPECT_GT(s["radio"]["packets_lost"].get<uint64_t>(), 0u);
  EXPECT_EQ(s["radio_channel"]["accounting"]["receiver_agrees"], true);
  EXPECT_FALSE(s["radio_channel"]["downlink"].contains("faults"));
}

TEST(FaultRun, TheSameFaultsFromTheFileOrTheCommandLineGiveTheSameBits) {
  const auto file = scratch("fault-file") / "radio_faults.yaml";
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << hil::test::read_file(std::filesystem::path(HIL_SOURCE_DIR) / "scenarios/static_level.yaml")
                      << "faults:\n"
                         "  - {kind: radio_bit_errors, target: uplink, start_s: 0.4, duration_s: 0.4, value: 0.002}\n"
                         "  - {kind: radio_fade, target: uplink, start_s: 1.2, duration_s: 0.2}\n";
  const auto from_file = scratch("fault-file-run"), from_option = scratch("fault-option-run"), ipc = scratch("fault-ipc-run");
  ASSERT_EQ(hil(file.string() + " --duration 2 --transport inproc --quiet --out " + from_file.string(), from_file).exit_code, 0);
  ASSERT_EQ(hil(kStatic + kRadioFaults + " --transport inproc --quiet --out " + from_option.string(), from_option).exit_code, 0);
  ASSERT_EQ(hil(kStatic + kRadioFaults + " --transport ipc --quiet --out " + ipc.string(), ipc).exit_code, 0);
  EXPECT_EQ(hil::test::sha256_of(from_file / "samples.csv"), hil::test::sha256_of(from_option / "samples.csv"));
  EXPECT_EQ(hil::test::sha256_of(from_option / "samples.csv"), hil::test::sha256_of(ipc / "samples.csv"));
  const auto a = summary(from_file), b = summary(from_option);
  EXPECT_EQ(a["radio_channel"]["uplink"]["faults"], b["radio_channel"]["uplink"]["faults"]);
  EXPECT_EQ(a["faults"][0]["draw_seed"], b["faults"][0]["draw_seed"]);
  EXPECT_EQ(a["faults"][1]["line"], 13) << "the file's fault has its line";
  EXPECT_TRUE(b["faults"][1]["line"].is_null());
  // Its option reproduces it.
  EXPECT_EQ(a["faults"][1]["option"], "kind=radio_fade,target=uplink,start_s=1.2,duration_s=0.2");
}

TEST(FaultRun, FaultBeforeTheScenarioTakesOneValue) {
  const auto dir = scratch("fault-first");
  const auto r = hil("--fault kind=radio_fade,target=uplink,start_s=0.1 --fault kind=radio_fade,target=downlink,start_s=0.2 " +
                         kStatic + " --transport inproc --quiet --out " + dir.string(),
                     dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(dir)["faults"].size(), 2u);
  // The same for the node faults' own option.
  const auto node_first = scratch("inject-first");
  const auto n = hil("--inject-node-fault firmware:crash@0.5 " + kStatic + " --transport ipc --quiet --out " + node_first.string(),
                     node_first);
  EXPECT_EQ(n.exit_code, 3) << n.err;
  EXPECT_EQ(summary(node_first)["error"]["node"], "firmware");
}

TEST(FaultRun, NodeCrashInFaultsIsInjectNodeFault) {
  const auto by_fault = scratch("fault-crash"), by_option = scratch("inject-crash");
  const std::string common = kStatic + " --transport ipc --quantum-ms 10 --quiet --out ";
  const auto a = hil(common + by_fault.string() + " --fault kind=node_crash,target=firmware,start_s=1.5", by_fault);
  const auto b = hil(common + by_option.string() + " --inject-node-fault firmware:crash@1.5", by_option);
  EXPECT_EQ(a.exit_code, 3) << a.err;
  EXPECT_EQ(b.exit_code, 3) << b.err;
  const auto sa = summary(by_fault), sb = summary(by_option);
  EXPECT_EQ(sa["status"], "failed");
  EXPECT_EQ(sa["error"]["node"], sb["error"]["node"]);
  EXPECT_EQ(sa["error"]["t_s"], sb["error"]["t_s"]);
  EXPECT_EQ(sa["radio"]["radio_bin_sha256"], sb["radio"]["radio_bin_sha256"]);
  EXPECT_EQ(sa["device_time_s"], sb["device_time_s"]);
  ASSERT_EQ(sa["faults"].size(), 1u);
  EXPECT_EQ(sa["faults"][0]["applier"], "harness");
  EXPECT_EQ(sa["faults"][0]["applied"]["t_s"], 1.5);
  EXPECT_EQ(sa["faults"][0]["applied"]["location"], "node firmware");
  EXPECT_NE(sa["faults"][0]["applied"]["what"].get<std::string>().find("signal 6"), std::string::npos);
  EXPECT_FALSE(sb.contains("faults")) << "a run without faults: has no faults entry";
}

TEST(FaultRun, AFaultAfterANodeDiedIsRecordedNullWithAWarning) {
  const auto dir = scratch("fault-after-crash");
  const auto r = hil(kStatic + " --transport ipc --quiet --out " + dir.string() +
                         " --inject-node-fault firmware:crash@0.5 --fault kind=radio_fade,target=uplink,start_s=1.5",
                     dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const auto s = summary(dir);
  ASSERT_EQ(s["faults"].size(), 1u);
  EXPECT_TRUE(s["faults"][0]["applied"].is_null());
  bool warned = false;
  for (const auto& w : s["warnings"]) warned = warned || w.get<std::string>().starts_with("fault 0 (radio_fade on uplink");
  EXPECT_TRUE(warned) << s["warnings"].dump();
}

TEST(FaultRun, NodeCrashInProcessIsRefused) {
  const auto dir = scratch("fault-crash-inproc");
  const auto r = hil(kStatic + " --transport inproc --out " + (dir / "out").string() +
                         " --fault kind=node_crash,target=device,start_s=0.5",
                     dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--fault 'kind=node_crash,target=device,start_s=0.5': kind: node_crash needs the node in its own process"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

// ---- The node-applied layers, confirmed by the device and the firmware nodes ----
// Every layer a node applies, confirmed by that node (the device's and the firmware's fault injection).

struct LayerFault {
  const char* layer;
  const char* fault;
};

TEST(FaultRun, EveryNodeAppliedLayerIsConfirmed) {
  const std::vector<LayerFault> layers = {
      {"sensor", "kind=sensor_stuck_at,target=gyro_y,start_s=0.5,value=1.5"},
      {"analog", "kind=amplifier_short_to_ground,target=acc_x,start_s=0.5,duration_s=0.5"},
      {"adc", "kind=adc_sar_bit_stuck_1,target=adc,start_s=0.5,bit=7"},
      {"thermal", "kind=thermal_offset,target=temp,start_s=0.5,value=3"},
      {"power", "kind=brown_out,target=mcu,start_s=0.5,duration_s=0.01"},
      {"clock", "kind=oscillator_drift,target=mcu,start_s=0.5,value=500"},
      {"memory", "kind=nvm_bit_flip,target=nvm,start_s=0.5,offset=4,bit=2"},
  };
  for (const auto& [layer, fault] : layers) {
    const auto dir = scratch(std::string("fault-layer-") + layer);
    const auto r = hil(kStatic + " --transport inproc --quiet --out " + dir.string() + " --fault " + fault, dir);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << layer << ": " << r.err;
    const auto s = summary(dir);
    EXPECT_NE(s["status"], "fault_not_confirmed") << layer;
    ASSERT_FALSE(s["faults"][0]["applied"].is_null()) << layer;
    EXPECT_GE(s["faults"][0]["applied"]["t_s"].get<double>(), 0.5) << layer;
    EXPECT_FALSE(s["faults"][0]["applied"]["location"].get<std::string>().empty()) << layer;
  }
}

TEST(FaultRun, ASymbolTheFirmwareDoesNotHaveIsBadInput) {
  const auto file = scratch("fault-symbol") / "s.yaml";
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << hil::test::read_file(std::filesystem::path(HIL_SOURCE_DIR) / "scenarios/static_level.yaml")
                      << "faults:\n  - kind: ram_bit_flip\n    target: scan_rng\n    start_s: 0.5\n    offset: 0\n    bit: 1\n";
  const auto out = file.parent_path() / "out";
  const auto r = hil(file.string() + " --transport inproc --out " + out.string(), file.parent_path() / "log");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(file.string() + ":13: faults[0].target: firmware node: "), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << "nothing is written for bad input";
}

}  // namespace
