// A run's faults: the Configure frames the runner builds for each node, a node's refusal as bad input,
// and what summary.json's `faults` says of each (docs/fault-injection.md).
#include <gtest/gtest.h>

#include <fstream>

#include <unistd.h>

#include "hil/run/fault_section.hpp"
#include "hil/run/run_faults.hpp"

namespace {

using hil::harness::ConfigError;
using hil::harness::OptionError;

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";

// One fault of each applier, in this order: device (line 9), firmware (10), radio (11), node (12),
// device again with its fields on lines of their own (13-17).
hil::harness::Scenario scenario() {
  const auto dir = std::filesystem::temp_directory_path() / ("hil-run-faults-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "s.yaml";
  std::ofstream(file) << "name: f\nduration_s: 2\nseed: 7\nmotion:\n  kind: static\ndevice:\n  profile: paper\nfaults:\n"
                         "  - {kind: sensor_stuck_at, target: gyro_y, start_s: 1.3, duration_s: 0.5, value: 1.5}\n"
                         "  - {kind: ram_bit_flip, target: scan_ring, start_s: 0.5, offset: random, bit: 3}\n"
                         "  - {kind: radio_fade, target: uplink, start_s: 0.2, duration_s: 0.1}\n"
                         "  - {kind: node_hang, target: rig, start_s: 1.9}\n"
                         "  - kind: adc_sar_bit_stuck_1\n"
                         "    target: adc\n"
                         "    start_s: 0.1\n"
                         "    bit: 7\n";
  auto s = hil::harness::load_scenario(file, kProfiles);
  hil::harness::add_faults(s, {hil::harness::parse_fault_option("kind=brown_out,target=mcu,start_s=1,duration_s=0.002")});
  return s;
}

TEST(RunFaults, EachFaultGoesToTheNodeThatAppliesIt) {
  const auto s = scenario();
  hil::harness::NodeFaultRequest option;
  option.node = "device";
  option.fault.set_kind(hil::v1::NodeFault::KIND_CRASH);
  option.fault.set_at_t_ns(1'000'000'000);
  const auto routed = hil::harness::route_faults(s, {option});

  hil::v1::Configure device, firmware, rig;
  hil::harness::add_node_faults(routed, "device", device);
  hil::harness::add_node_faults(routed, "firmware", firmware);
  hil::harness::add_node_faults(routed, "rig", rig);
  // The device: the sensor and ADC faults, whole, with their ids and draw seeds; the --inject-node-fault crash.
  ASSERT_EQ(device.injected_faults_size(), 2);
  EXPECT_EQ(device.injected_faults(0).SerializeAsString(), s.faults[0].fault.SerializeAsString());
  EXPECT_EQ(device.injected_faults(1).id(), 4u);
  EXPECT_EQ(device.injected_faults(1).kind(), hil::v1::Fault::KIND_ADC_SAR_BIT_STUCK_1);
  EXPECT_EQ(device.injected_faults(1).bit(), 7u);
  ASSERT_EQ(device.faults_size(), 1);
  EXPECT_EQ(device.faults(0).kind(), hil::v1::NodeFault::KIND_CRASH);
  // The firmware: the memory fault and the command line's brown-out.
  ASSERT_EQ(firmware.injected_faults_size(), 2);
  EXPECT_EQ(firmware.injected_faults(0).kind(), hil::v1::Fault::KIND_RAM_BIT_FLIP);
  EXPECT_EQ(firmware.injected_faults(0).offset(), -1);
  EXPECT_EQ(firmware.injected_faults(0).draw_seed(), hil::harness::fault_draw_seed(7, 1));
  EXPECT_EQ(firmware.injected_faults(1).kind(), hil::v1::Fault::KIND_BROWN_OUT);
  EXPECT_EQ(firmware.injected_faults(1).id(), 5u);
  EXPECT_EQ(firmware.injected_faults(1).duration_ns(), 2'000'000);
  EXPECT_EQ(firmware.faults_size(), 0);
  // The rig: the node fault, as --inject-node-fault rig:hang@1.9 would give it; nothing of the unit.
  EXPECT_EQ(rig.injected_faults_size(), 0);
  ASSERT_EQ(rig.faults_size(), 1);
  EXPECT_EQ(rig.faults(0).kind(), hil::v1::NodeFault::KIND_HANG);
  EXPECT_EQ(rig.faults(0).SerializeAsString(), hil::harness::parse_node_fault("rig:hang@1.9").fault.SerializeAsString());
  // The radio channel's own.
  ASSERT_EQ(routed.radio.size(), 1u);
  EXPECT_EQ(routed.radio[0].id(), 2u);
}

TEST(RunFaults, NoFaultsLeaveTheConfigureFramesAsTheyWere) {
  hil::harness::Scenario s;
  const auto routed = hil::harness::route_faults(s, {});
  for (const char* node : {"rig", "device", "firmware"}) {
    hil::v1::Configure c;
    hil::harness::add_node_faults(routed, node, c);
    EXPECT_EQ(c.ByteSizeLong(), 0u) << node;
  }
}

TEST(RunFaults, ARejectedFaultIsBadInputNamingTheFileTheLineAndTheField) {
  const auto s = scenario();
  hil::v1::Ready ready;
  EXPECT_NO_THROW(hil::harness::check_rejected_faults(s, "firmware", ready));
  auto* r = ready.add_rejected_faults();
  r->set_id(1);
  r->set_reason("target: no symbol 'scan_ring'");
  try {
    hil::harness::check_rejected_faults(s, "firmware", ready);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), s.file.string() + ":10: faults[1].target: firmware node: no symbol 'scan_ring'");
  }
  // The field's own line when it has one; the entry without a field.
  r->set_id(4);
  r->set_reason("bit: the SAR register has no bit 7");
  try {
    hil::harness::check_rejected_faults(s, "device", ready);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), s.file.string() + ":16: faults[4].bit: device node: the SAR register has no bit 7");
  }
  r->set_reason("the SAR register has no bit 7");
  try {
    hil::harness::check_rejected_faults(s, "device", ready);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), s.file.string() + ":13: faults[4]: device node: the SAR register has no bit 7");
  }
  // A command line's fault names the option.
  r->set_id(5);
  r->set_reason("duration_s: too short to reset the MCU");
  try {
    hil::harness::check_rejected_faults(s, "firmware", ready);
    ADD_FAILURE();
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--fault 'kind=brown_out,target=mcu,start_s=1,duration_s=0.002': duration_s: firmware node: too short to reset the MCU");
  }
}

hil::v1::FaultApplied applied(uint32_t id, int64_t t_ns, bool ended = false) {
  hil::v1::FaultApplied a;
  a.set_id(id);
  a.set_t_ns(t_ns);
  a.set_ended(ended);
  a.set_location("somewhere");
  a.set_what("something");
  a.set_old_value(0);
  a.set_new_value(1);
  a.set_activations(ended ? 1 : 0);
  return a;
}

TEST(RunFaults, SummaryRecordsEachFaultWithItsConfirmation) {
  const auto s = scenario();
  hil::harness::FaultLedger ledger(s);
  ledger.record("device", std::vector{applied(0, 1'300'000'000), applied(0, 1'800'000'000, true), applied(4, 100'000'000)});
  ledger.record("firmware", std::vector{applied(1, 500'000'000), applied(5, 1'000'000'000)});
  ledger.record("radio channel", std::vector{applied(2, 200'000'000), applied(2, 300'000'000, true)});
  nlohmann::json summary;
  const hil::harness::FaultLedger::Reach reach{2'000'000'000, 2'000'000'000, 2'000'000'000, 2'000'000'000};
  // The rig's hang at 1.9 s: the rig failed, as the run ends.
  const hil::harness::NodeFailure hang("rig", 1'750'000'000, "node 'rig' did not answer within 1 s (wall)");
  const auto problems = ledger.report(reach, hang, false, summary);
  EXPECT_TRUE(problems.empty()) << problems.front();
  const auto& faults = summary["faults"];
  ASSERT_EQ(faults.size(), 6u);
  const auto& f0 = faults[0];
  EXPECT_EQ(f0["id"], 0);
  EXPECT_EQ(f0["kind"], "sensor_stuck_at");
  EXPECT_EQ(f0["target"], "gyro_y");
  EXPECT_EQ(f0["line"], 9);
  EXPECT_EQ(f0["applier"], "device");
  EXPECT_EQ(f0["option"], "kind=sensor_stuck_at,target=gyro_y,start_s=1.3,duration_s=0.5,value=1.5");
  EXPECT_EQ(f0["start_s"], 1.3);
  EXPECT_EQ(f0["duration_s"], 0.5);
  EXPECT_TRUE(f0["period_s"].is_null());
  EXPECT_TRUE(f0["duty"].is_null());
  EXPECT_EQ(f0["value"], 1.5);
  EXPECT_FALSE(f0.contains("bit")) << "fields a kind does not use are absent";
  EXPECT_EQ(f0["draw_seed"], hil::harness::fault_draw_seed(7, 0));
  EXPECT_EQ(f0["applied"]["t_s"], 1.3);
  EXPECT_EQ(f0["applied"]["location"], "somewhere");
  EXPECT_TRUE(f0["applied"]["old_value"].is_null()) << "a sensor fault has no old value";
  EXPECT_EQ(f0["ended"]["t_s"], 1.8);
  EXPECT_EQ(f0["ended"]["activations"], 1);
  EXPECT_EQ(faults[1]["offset"], -1);
  EXPECT_EQ(faults[1]["bit"], 3);
  EXPECT_EQ(faults[1]["applied"]["old_value"], 0);
  EXPECT_EQ(faults[1]["applied"]["new_value"], 1);
  EXPECT_TRUE(faults[1]["ended"].is_null());
  EXPECT_EQ(faults[2]["applier"], "radio channel");
  EXPECT_EQ(faults[3]["applier"], "harness");
  EXPECT_EQ(faults[3]["applied"]["location"], "node rig");
  EXPECT_EQ(faults[3]["applied"]["t_s"], 1.9);
  EXPECT_TRUE(faults[5]["line"].is_null()) << "a command line's fault has no line";
  EXPECT_FALSE(summary.contains("warnings"));
}

TEST(RunFaults, AFaultItsNodeDiedBeforeIsNullWithAWarning) {
  const auto s = scenario();
  hil::harness::FaultLedger ledger(s);
  ledger.record("device", std::vector{applied(4, 100'000'000)});
  ledger.record("firmware", std::vector{applied(1, 500'000'000)});
  ledger.record("radio channel", std::vector{applied(2, 200'000'000)});
  // The device crashed in the step that ended at 1.25 s: the sensor fault at 1.3 s never took effect, nor
  // the rig's hang, nor the brown-out at 1 s (the firmware got no further than the device).
  const hil::harness::NodeFailure crash("device", 1'000'000'000, "node 'device' (pid 1) was killed by signal 6");
  const hil::harness::FaultLedger::Reach reach{1'000'000'000, 1'000'000'000, 1'000'000'000, 1'000'000'000};
  nlohmann::json summary;
  const auto problems = ledger.report(reach, crash, false, summary);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_TRUE(summary["faults"][0]["applied"].is_null());
  EXPECT_TRUE(summary["faults"][3]["applied"].is_null());
  EXPECT_TRUE(summary["faults"][5]["applied"].is_null());
  ASSERT_EQ(summary["warnings"].size(), 3u);
  EXPECT_EQ(summary["warnings"][0],
            "fault 0 (sensor_stuck_at on gyro_y at 1.300000 s) never took effect: node 'device' failed at 1.000000 s, "
            "before its start");
}

TEST(RunFaults, AFaultANodeWentPastWithoutConfirmingIsAnError) {
  const auto s = scenario();
  hil::harness::FaultLedger ledger(s);
  ledger.record("device", std::vector{applied(4, 100'000'000)});
  // A confirmation from a node that was not given the fault is an error too.
  ledger.record("firmware", std::vector{applied(0, 1'300'000'000)});
  const hil::harness::FaultLedger::Reach reach{2'000'000'000, 2'000'000'000, 2'000'000'000, 2'000'000'000};
  nlohmann::json summary;
  const auto problems = ledger.report(reach, std::nullopt, false, summary);
  // 0 (device), 1 and 5 (firmware), 2 (radio), 3 (the rig did not hang): all went past their start.
  ASSERT_EQ(problems.size(), 6u);
  EXPECT_EQ(problems[0], "firmware confirmed fault 0, which it was not given");
  EXPECT_EQ(problems[1], "fault 0 (sensor_stuck_at on gyro_y at 1.300000 s): the device went past its start (to 2.000000 s) "
                         "and did not confirm it");
  EXPECT_NE(problems[4].find("fault 3 (node_hang on rig at 1.900000 s): the harness went past"), std::string::npos) << problems[4];
}

TEST(RunFaults, NoFaultsNoSummaryEntry) {
  hil::harness::Scenario s;
  hil::harness::FaultLedger ledger(s);
  nlohmann::json summary = nlohmann::json::object();
  EXPECT_TRUE(ledger.report({}, std::nullopt, false, summary).empty());
  EXPECT_EQ(summary.dump(), "{}");
}

}  // namespace
