// The `faults:` list and `--fault`: what they accept, what they refuse and how they say it
// (docs/fault-injection.md).
#include <gtest/gtest.h>

#include <fstream>

#include <unistd.h>

#include "hil/device/rng.hpp"
#include "hil/run/fault_section.hpp"
#include "hil/run/scenario.hpp"

namespace {

using hil::harness::ConfigError;
using hil::harness::OptionError;

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";
// Lines 1-8: name, duration_s, seed, motion, motion.kind, device, device.profile, faults; the first entry at 9.
const std::string kHead = "name: f\nduration_s: 2\nseed: 7\nmotion:\n  kind: static\ndevice:\n  profile: paper\nfaults:\n";

std::filesystem::path write_scenario(const std::string& faults) {
  const auto dir = std::filesystem::temp_directory_path() / ("hil-fault-section-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "s.yaml";
  std::ofstream(file) << kHead << faults;
  return file;
}

hil::harness::Scenario load(const std::string& faults) { return hil::harness::load_scenario(write_scenario(faults), kProfiles); }

// Loading must throw a ConfigError whose message is "FILE:LINE: FIELD: ..." and contains `expected`.
void expect_error(const std::string& faults, int line, const std::string& field, const std::string& expected) {
  const auto file = write_scenario(faults);
  try {
    hil::harness::load_scenario(file, kProfiles);
    ADD_FAILURE() << "accepted:\n" << faults;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.field(), field) << what;
    EXPECT_TRUE(what.starts_with(file.string() + ":" + std::to_string(line) + ": " + field + ": ")) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << "expected: " << expected << "\ngot: " << what;
  }
}

TEST(FaultSection, ReadsEveryFieldOfAnIntermittentFault) {
  const auto s = load("  - kind: sensor_stuck_at\n    target: gyro_y\n    start_s: 1.3\n    duration_s: 0.5\n"
                      "    period_s: 0.1\n    duty: 0.3\n    value: 1.5\n");
  ASSERT_EQ(s.faults.size(), 1u);
  const auto& f = s.faults[0];
  EXPECT_EQ(f.kind, "sensor_stuck_at");
  EXPECT_EQ(f.line, 9);
  EXPECT_EQ(f.field_lines.at("target"), 10);
  EXPECT_EQ(f.fault.id(), 0u);
  EXPECT_EQ(f.fault.kind(), hil::v1::Fault::KIND_SENSOR_STUCK_AT);
  EXPECT_EQ(f.fault.target(), "gyro_y");
  EXPECT_EQ(f.fault.start_ns(), 1'300'000'000);
  EXPECT_EQ(f.fault.duration_ns(), 500'000'000);
  EXPECT_EQ(f.fault.period_ns(), 100'000'000);
  EXPECT_EQ(f.fault.duty(), 0.3);
  EXPECT_EQ(f.fault.value(), 1.5);
  EXPECT_EQ(hil::harness::fault_applier(f), hil::harness::FaultApplier::device);
}

TEST(FaultSection, ADrawnOffsetDrawsTheBitOnlyWhenNoneIsGiven) {
  const auto s = load("  - {kind: ram_bit_flip, target: scan_ring, start_s: 0.1, offset: random}\n"
                      "  - {kind: ram_bit_flip, target: scan_ring, start_s: 0.2, offset: random, bit: 5}\n");
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_FALSE(s.faults[0].fault.has_bit());
  ASSERT_TRUE(s.faults[1].fault.has_bit());
  EXPECT_EQ(s.faults[1].fault.bit(), 5u);
  EXPECT_EQ(hil::harness::fault_option_text(s.faults[0]).find("bit="), std::string::npos);
  EXPECT_NE(hil::harness::fault_option_text(s.faults[1]).find(",bit=5"), std::string::npos);
}

TEST(FaultSection, DrawSeedIsTheFaultsOwnStreamOfTheRunsSeed) {
  const auto s = load("  - {kind: nvm_bit_flip, target: nvm, start_s: 0.1, offset: random, bit: 3}\n"
                      "  - {kind: ram_bit_flip, target: scan_ring, start_s: 0.2, offset: 12, bit: 7}\n");
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].fault.offset(), -1);
  EXPECT_EQ(s.faults[1].fault.offset(), 12);
  for (uint32_t id = 0; id < 2; ++id) {
    EXPECT_EQ(s.faults[id].fault.id(), id);
    EXPECT_EQ(s.faults[id].fault.draw_seed(),
              hil::device::Rng::for_stream(7, hil::harness::kFaultDrawStreams + id).next());
  }
  EXPECT_NE(s.faults[0].fault.draw_seed(), s.faults[1].fault.draw_seed());
  EXPECT_EQ(hil::harness::fault_applier(s.faults[1]), hil::harness::FaultApplier::firmware);
}

TEST(FaultSection, NodeFaultsNameTheirNode) {
  const auto s = load("  - {kind: node_crash, target: firmware, start_s: 0.5}\n");
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].node, "firmware");
  EXPECT_EQ(s.faults[0].fault.start_ns(), 500'000'000);
  EXPECT_EQ(hil::harness::fault_applier(s.faults[0]), hil::harness::FaultApplier::node);
}

TEST(FaultSection, EveryKindOfTheProtocolHasItsRules) {
  const auto* e = hil::v1::Fault::Kind_descriptor();
  const auto names = hil::harness::fault_kind_names();
  EXPECT_EQ(names.size(), static_cast<size_t>(e->value_count() - 1 + 2));  // without UNSPECIFIED, with the node kinds
  for (const auto& name : names) {
    hil::harness::ScenarioFault f;
    f.kind = name;
    EXPECT_NO_THROW(hil::harness::fault_applier(f)) << name;
  }
}

TEST(FaultSection, EveryKindLoadsWithItsFields) {
  const std::string all =
      "  - {kind: sensor_stuck_at, target: acc_x, start_s: 0.1, value: 2}\n"
      "  - {kind: sensor_stuck_last, target: acc_y, start_s: 0.1}\n"
      "  - {kind: sensor_offset_step, target: acc_z, start_s: 0.1, value: -0.2}\n"
      "  - {kind: sensor_offset_drift, target: gyro_x, start_s: 0.1, rate_per_s: 0.01}\n"
      "  - {kind: sensor_gain_change, target: gyro_y, start_s: 0.1, value: 0.5}\n"
      "  - {kind: sensor_noise_burst, target: gyro_z, start_s: 0.1, duration_s: 0.2, value: 0.3}\n"
      "  - {kind: sensor_disconnected, target: gyro_z, start_s: 0.1}\n"
      "  - {kind: amplifier_short_to_ground, target: temp, start_s: 0.1}\n"
      "  - {kind: amplifier_short_to_supply, target: acc_x, start_s: 0.1}\n"
      "  - {kind: amplifier_open_input, target: acc_x, start_s: 0.1}\n"
      "  - {kind: filter_cutoff_shift, target: acc_x, start_s: 0.1, value: 2}\n"
      "  - {kind: amplifier_offset_step, target: acc_x, start_s: 0.1, value: 0.01}\n"
      "  - {kind: adc_sar_bit_stuck_0, target: adc, start_s: 0.1, bit: 11}\n"
      "  - {kind: adc_sar_bit_stuck_1, target: adc, start_s: 0.1, bit: 0}\n"
      "  - {kind: adc_comparator_offset, target: adc, start_s: 0.1, value: 0.002}\n"
      "  - {kind: adc_reference_drop, target: adc, start_s: 0.1, value: 0.1}\n"
      "  - {kind: adc_no_end_of_conversion, target: adc, start_s: 0.1}\n"
      "  - {kind: thermal_stuck, target: temp, start_s: 0.1}\n"
      "  - {kind: thermal_open, target: temp, start_s: 0.1}\n"
      "  - {kind: thermal_offset, target: temp, start_s: 0.1, value: 3}\n"
      "  - {kind: brown_out, target: mcu, start_s: 0.1, duration_s: 0.005}\n"
      "  - {kind: battery_sag, target: mcu, start_s: 0.1, value: 0.4}\n"
      "  - {kind: oscillator_drift, target: mcu, start_s: 0.1, value: 200}\n"
      "  - {kind: ram_bit_flip, target: scan_ring, start_s: 0.1, offset: 0, bit: 0}\n"
      "  - {kind: nvm_bit_flip, target: nvm, start_s: 0.1, offset: 5, bit: 1}\n"
      "  - {kind: nvm_byte_write, target: nvm, start_s: 0.1, offset: 5, value: 255}\n"
      "  - {kind: nvm_page_erase, target: nvm, start_s: 0.1}\n"
      "  - {kind: radio_bit_errors, target: uplink, start_s: 0.1, duration_s: 0.5, value: 0.001}\n"
      "  - {kind: radio_burst_errors, target: downlink, start_s: 0.1, parameters: [0.001, 0.1, 0.5]}\n"
      "  - {kind: radio_fade, target: uplink, start_s: 0.1, duration_s: 0.2, period_s: 0.05, duty: 0.5}\n"
      "  - {kind: node_crash, target: device, start_s: 0.1}\n"
      "  - {kind: node_hang, target: rig, start_s: 0.1}\n"
      "firmware: {battery_v: 3.7}\n";  // battery_sag needs a measured battery
  const auto s = load(all);
  EXPECT_EQ(s.faults.size(), hil::harness::fault_kind_names().size());
  for (const auto& f : s.faults) {
    // Every kind's --fault text reads back into the same fault.
    auto back = hil::harness::parse_fault_option(hil::harness::fault_option_text(f));
    back.fault.set_id(f.fault.id());
    back.fault.set_draw_seed(f.fault.draw_seed());
    EXPECT_EQ(back.kind, f.kind);
    EXPECT_EQ(back.node, f.node);
    EXPECT_EQ(back.fault.SerializeAsString(), f.fault.SerializeAsString()) << hil::harness::fault_option_text(f);
  }
}

TEST(FaultSection, FaultOptionRoundTrips) {
  const std::string text = "kind=sensor_stuck_at,target=gyro_y,start_s=1.3,duration_s=0.5,period_s=0.1,duty=0.3,value=1.5";
  const auto f = hil::harness::parse_fault_option(text);
  EXPECT_EQ(f.line, 0);
  EXPECT_EQ(f.fault.start_ns(), 1'300'000'000);
  EXPECT_EQ(hil::harness::fault_option_text(f), text);
  // Values that need every digit keep them.
  const auto g = hil::harness::parse_fault_option("kind=radio_bit_errors,target=uplink,start_s=0.000000001,value=0.1234567890123456789");
  EXPECT_EQ(g.fault.start_ns(), 1);
  const auto back = hil::harness::parse_fault_option(hil::harness::fault_option_text(g));
  EXPECT_EQ(back.fault.value(), g.fault.value());
  EXPECT_EQ(back.fault.start_ns(), 1);
  const auto b = hil::harness::parse_fault_option("kind=radio_burst_errors,target=uplink,start_s=0.5,parameters=0.01;0.2;0.5");
  ASSERT_EQ(b.fault.parameters_size(), 3);
  EXPECT_EQ(b.fault.parameters(2), 0.5);
  EXPECT_EQ(hil::harness::fault_option_text(b), "kind=radio_burst_errors,target=uplink,start_s=0.5,parameters=0.01;0.2;0.5");
}

TEST(FaultSection, FaultOptionErrorsNameTheOptionAndTheField) {
  auto expect_option_error = [](const std::string& text, const std::string& expected) {
    try {
      hil::harness::parse_fault_option(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const OptionError& e) {
      const std::string what = e.what();
      EXPECT_TRUE(what.starts_with("--fault '" + text + "': ")) << what;
      EXPECT_NE(what.find(expected), std::string::npos) << "expected: " << expected << "\ngot: " << what;
    }
  };
  expect_option_error("kind=sensor_stuck_at,target=gyro_y,start_s=1", "value: required field is missing");
  expect_option_error("kind=bogus,target=gyro_y,start_s=1", "kind: unknown fault kind 'bogus'");
  expect_option_error("kind=sensor_stuck_at,target=gyro_y,start_s=1,value=1,bit=2", "bit: kind sensor_stuck_at takes no bit");
  expect_option_error("kind=sensor_stuck_at,target=gyro_y,start_s=1,value=1,colour=red", "colour: unknown field");
  expect_option_error("kind=sensor_stuck_at,target", "expected KEY=VALUE items");
  expect_option_error("kind=sensor_stuck_at,kind=sensor_stuck_last", "kind: given twice");
  expect_option_error("kind=radio_fade,target=sideways,start_s=1", "target: kind radio_fade acts on downlink, uplink, got 'sideways'");
}

TEST(FaultSection, AddFaultsChecksAgainstTheScenarioAndNumbersAfterTheFile) {
  auto s = load("  - {kind: radio_fade, target: uplink, start_s: 0.1}\n");
  hil::harness::add_faults(s, {hil::harness::parse_fault_option("kind=thermal_offset,target=temp,start_s=1,value=2")});
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[1].fault.id(), 1u);
  EXPECT_EQ(s.faults[1].fault.draw_seed(), hil::harness::fault_draw_seed(7, 1));
  EXPECT_THROW(hil::harness::add_faults(s, {hil::harness::parse_fault_option("kind=thermal_offset,target=temp,start_s=2,value=2")}),
               OptionError);
  try {
    hil::harness::add_faults(s, {hil::harness::parse_fault_option("kind=sensor_stuck_last,target=gyro_q,start_s=1")});
    ADD_FAILURE();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("--fault 'kind=sensor_stuck_last,target=gyro_q,start_s=1': target: no accelerometer or "
                                         "gyroscope channel 'gyro_q' in profile paper"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(s.faults.size(), 2u);
}

// ---- Every bad entry names the file, the line and the field ----

TEST(FaultSection, UnknownKind) {
  expect_error("  - kind: sensor_stuck\n    target: gyro_y\n    start_s: 1\n", 9, "faults[0].kind", "unknown fault kind 'sensor_stuck'");
}

TEST(FaultSection, UnknownChannel) {
  expect_error("  - kind: sensor_stuck_at\n    target: gyro_q\n    start_s: 1\n    value: 1\n", 10, "faults[0].target",
               "no accelerometer or gyroscope channel 'gyro_q' in profile paper (acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z)");
  expect_error("  - {kind: sensor_stuck_last, target: temp, start_s: 1}\n", 9, "faults[0].target",
               "no accelerometer or gyroscope channel 'temp'");
  expect_error("  - {kind: thermal_open, target: gyro_x, start_s: 1}\n", 9, "faults[0].target", "no thermal channel 'gyro_x'");
  expect_error("  - {kind: adc_no_end_of_conversion, target: dac, start_s: 1}\n", 9, "faults[0].target",
               "kind adc_no_end_of_conversion acts on adc, got 'dac'");
  expect_error("  - {kind: node_hang, target: receiver, start_s: 1}\n", 9, "faults[0].target", "acts on device, firmware, rig");
  expect_error("  - {kind: ram_bit_flip, target: '1x', start_s: 1, offset: 0, bit: 0}\n", 9, "faults[0].target",
               "must be a firmware symbol or region");
}

TEST(FaultSection, StartPastTheEnd) {
  expect_error("  - {kind: radio_fade, target: uplink, start_s: 2}\n", 9, "faults[0].start_s",
               "must be inside the run (before its end at 2 s), got 2");
  expect_error("  - {kind: radio_fade, target: uplink, start_s: -1}\n", 9, "faults[0].start_s", "must be in [0, 86400] s");
  // The second entry's line.
  expect_error("  - {kind: radio_fade, target: uplink, start_s: 1}\n  - {kind: radio_fade, target: uplink,\n     start_s: 5}\n",
               11, "faults[1].start_s", "must be inside the run");
}

TEST(FaultSection, MissingValue) {
  expect_error("  - kind: sensor_offset_step\n    target: gyro_y\n    start_s: 1\n", 9, "faults[0].value",
               "required field is missing (kind sensor_offset_step)");
  expect_error("  - {kind: brown_out, target: mcu, start_s: 1}\n", 9, "faults[0].duration_s", "required field is missing");
  expect_error("  - {kind: battery_sag, target: mcu, start_s: 1, value: 0.5}\n", 9, "faults[0].kind",
               "firmware.battery_v is 0 (not measured)");
  expect_error("  - {target: mcu, start_s: 1}\n", 9, "faults[0].kind", "required field is missing");
  expect_error("  - {kind: radio_fade, start_s: 1}\n", 9, "faults[0].target", "required field is missing");
  expect_error("  - {kind: radio_fade, target: uplink}\n", 9, "faults[0].start_s", "required field is missing");
  expect_error("  - {kind: ram_bit_flip, target: scan_ring, start_s: 1, bit: 0}\n", 9, "faults[0].offset", "required field is missing");
}

TEST(FaultSection, ForbiddenField) {
  expect_error("  - kind: sensor_stuck_last\n    target: gyro_y\n    start_s: 1\n    value: 3\n", 12, "faults[0].value",
               "kind sensor_stuck_last takes no value");
  expect_error("  - {kind: nvm_page_erase, target: nvm, start_s: 1, duration_s: 1}\n", 9, "faults[0].duration_s",
               "takes no duration_s (a single event happens once, at start_s)");
  expect_error("  - {kind: node_crash, target: rig, start_s: 1, period_s: 1, duty: 0.5}\n", 9, "faults[0].period_s",
               "a node fault happens once");
  expect_error("  - {kind: brown_out, target: mcu, start_s: 1, duration_s: 0.1, period_s: 0.2, duty: 0.5}\n", 9,
               "faults[0].period_s", "kind brown_out takes no period_s");
  expect_error("  - {kind: radio_fade, target: uplink, start_s: 1, colour: red}\n", 9, "faults[0].colour", "unknown field");
}

TEST(FaultSection, BadDutyAndPeriod) {
  for (const std::string duty : {"0", "1.5", "-0.1", ".nan"}) {
    expect_error("  - {kind: radio_fade, target: uplink, start_s: 1, period_s: 0.1, duty: " + duty + "}\n", 9, "faults[0].duty",
                 "must be in (0, 1], got " + duty);
  }
  expect_error("  - {kind: radio_fade, target: uplink, start_s: 1, period_s: 0, duty: 0.5}\n", 9, "faults[0].period_s",
               "must be in (0, 86400] s, got 0");
  expect_error("  - {kind: radio_fade, target: uplink, start_s: 1, duty: 0.5}\n", 9, "faults[0].period_s",
               "required with duty");
  expect_error("  - {kind: radio_fade, target: uplink, start_s: 1, duration_s: 0}\n", 9, "faults[0].duration_s",
               "must be in (0, 86400] s");
}

TEST(FaultSection, BadOffsetAndBit) {
  for (const std::string offset : {"-1", "1.5", "somewhere", "[1]"}) {
    expect_error("  - {kind: nvm_bit_flip, target: nvm, start_s: 1, bit: 0, offset: " + offset + "}\n", 9, "faults[0].offset",
                 "must be a byte offset (a whole number >= 0) or random");
  }
  expect_error("  - {kind: nvm_bit_flip, target: nvm, start_s: 1, bit: 8, offset: 0}\n", 9, "faults[0].bit", "must be in [0, 7]");
  expect_error("  - {kind: adc_sar_bit_stuck_1, target: adc, start_s: 1, bit: 12}\n", 9, "faults[0].bit",
               "must be in [0, 11] (the ADC's 12 bits), got 12");
  expect_error("  - {kind: nvm_byte_write, target: nvm, start_s: 1, offset: 0, value: 256}\n", 9, "faults[0].value",
               "must be in [0, 255]");
}

TEST(FaultSection, BadParameterValues) {
  expect_error("  - {kind: radio_bit_errors, target: uplink, start_s: 1, value: 0}\n", 9, "faults[0].value", "must be in (0, 1]");
  expect_error("  - {kind: radio_burst_errors, target: uplink, start_s: 1, parameters: [0.1, 0.2]}\n", 9, "faults[0].parameters",
               "must be [p_good_to_bad, p_bad_to_good, ber_bad]");
  expect_error("  - {kind: radio_burst_errors, target: uplink, start_s: 1, parameters: [0.1, 0, 0.5]}\n", 9,
               "faults[0].parameters[1]", "p_bad_to_good must be in (0, 1]");
  expect_error("  - {kind: adc_reference_drop, target: adc, start_s: 1, value: 6}\n", 9, "faults[0].value",
               "must be below the ADC's reference");
  expect_error("  7\n", 9, "faults", "must be a list");
}

}  // namespace
