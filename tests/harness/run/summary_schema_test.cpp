// summary.json's schema (hil/run/summary_schema.hpp) against real runs: every leaf of the summaries of
// runs that exercise every section (commands, a watchdog reset, the bench with VICON and the servo, a
// recorded motion, a crashed node, faults raised, injected faults, a faulty run's outcome against its
// twin, a waveform trace written and one not) is a path of the schema, so an expectation on any figure a
// run reports is accepted, and one on a figure no run reports is refused.
#include <gtest/gtest.h>

#include "../run_helpers.hpp"
#include "hil/run/summary_schema.hpp"

namespace {

using hil::test::hil;
using hil::test::scratch;
using hil::test::summary;
using hil::harness::find_summary_path;
using hil::harness::SummaryValue;

// Every leaf of `j` as a concrete path, lists of objects by index, with its JSON value.
void leaves(const nlohmann::json& j, const std::string& path, std::vector<std::pair<std::string, nlohmann::json>>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) leaves(v, path.empty() ? k : path + "." + k, out);
  } else if (j.is_array() && !j.empty() && j.front().is_object()) {
    for (size_t i = 0; i < j.size(); ++i) leaves(j[i], path + "[" + std::to_string(i) + "]", out);
  } else if (!j.is_array() || !path.ends_with("]")) {
    out.emplace_back(path, j);
  }
}

// An empty list that the schema knows as a list of objects ("commands.list[].status").
bool is_list_of_objects(const std::string& path) {
  const std::string prefix = hil::harness::summary_pattern_of(path) + "[].";
  for (const auto& entry : hil::harness::summary_schema()) {
    if (entry.pattern.starts_with(prefix)) return true;
  }
  return false;
}

bool kind_fits(SummaryValue kind, const nlohmann::json& v) {
  switch (kind) {
    case SummaryValue::number: return v.is_number();
    case SummaryValue::text: return v.is_string();
    case SummaryValue::boolean: return v.is_boolean();
    case SummaryValue::list: return v.is_array();
  }
  return false;
}

TEST(SummarySchema, EveryLeafOfRealRunsIsInTheSchemaWithItsType) {
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"default", "scenarios/rotation_60deg_1hz.yaml --duration 1.5"},
      {"commands", "tests/harness/run/firmware/commands.yaml"},
      {"watchdog", "tests/harness/run/firmware/watchdog.yaml"},
      {"bench", "scenarios/bench_rotation_60deg_1hz.yaml --duration 1.5"},
      {"recorded", "tests/harness/run/recorded/recorded_rotation.yaml --duration 1.5"},
      {"faults", "tests/harness/regression/expect_pass.yaml"},
      {"trace", "scenarios/static_level.yaml --duration 0.3 --trace " + scratch("schema-trace").string() + ".fst"},
      {"trace-crash", "scenarios/static_level.yaml --inject-node-fault firmware:crash@0.2 --trace " +
                          scratch("schema-trace-crash").string() + ".fst"},
      {"crash", "scenarios/static_level.yaml --inject-node-fault firmware:crash@0.5"
                " --fault kind=radio_fade,target=downlink,start_s=1"},  // never applied: null
      {"unit_faults", "scenarios/static_level.yaml --duration 1.5"
                      " --fault kind=radio_bit_errors,target=uplink,start_s=0.2,duration_s=0.5,period_s=0.1,duty=0.5,value=0.001"
                      " --fault 'kind=radio_burst_errors,target=uplink,start_s=0.9,parameters=0.001;0.1;0.5'"
                      " --fault kind=radio_fade,target=downlink,start_s=0.1,duration_s=0.1"},
      {"outcome", "scenarios/rotation_60deg_1hz.yaml --duration 1.5 --transport inproc "
                  "--fault 'kind=radio_fade,target=uplink,start_s=0.5,duration_s=0.2' --twin " +
                      scratch("schema-outcome-twin").string()},
  };
  size_t checked = 0;
  for (const auto& [name, args] : runs) {
    const auto dir = scratch("schema-" + name);
    const auto r = hil(args + " --quiet --out " + dir.string(), dir);
    ASSERT_TRUE(r.exit_code == 0 || (name.ends_with("crash") && r.exit_code == 3)) << name << ": " << r.err;
    std::vector<std::pair<std::string, nlohmann::json>> all;
    leaves(summary(dir), "", all);
    for (const auto& [path, value] : all) {
      if (value.is_array() && value.empty() && is_list_of_objects(path)) continue;  // no element to check
      const auto* entry = find_summary_path(path);
      EXPECT_NE(entry, nullptr) << name << ": summary.json holds " << path << ", missing from summary_schema.cpp";
      if (entry && !value.is_null()) EXPECT_TRUE(kind_fits(entry->value, value)) << name << ": " << path << " = " << value.dump();
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000u);
}

TEST(SummarySchema, ConcretePathsMapToTheirPatterns) {
  EXPECT_EQ(hil::harness::summary_pattern_of("channels[gyro_z].rms_error"), "channels[].rms_error");
  EXPECT_EQ(hil::harness::summary_pattern_of("commands.list[3].status"), "commands.list[].status");
  EXPECT_EQ(hil::harness::summary_pattern_of("radio..gaps"), "");
  EXPECT_EQ(hil::harness::summary_pattern_of("channels[].max"), "");
  EXPECT_EQ(hil::harness::summary_pattern_of("channels[x"), "");
  ASSERT_NE(find_summary_path("commands.by_status.refused"), nullptr);
  EXPECT_EQ(find_summary_path("channels[gyro_z]"), nullptr) << "an element is not a value";
  EXPECT_EQ(find_summary_path("radio.sequence_gap"), nullptr);
}

}  // namespace
