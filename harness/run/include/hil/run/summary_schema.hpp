// The paths a run's summary.json can hold, kept beside the code that writes it, so that a scenario's
// `expect:` block is checked against them before the run starts (docs/scenarios.md, "Expectations").
// tests/harness/run/summary_schema_test.cpp holds real runs' summaries to it: a new figure in
// summary.json that is not listed here fails that test.
#pragma once

#include <string>
#include <vector>

namespace hil::harness {

enum class SummaryValue { number, text, boolean, list };

struct SummaryPath {
  // Keys separated by dots; "name[]" is every element of a list of objects, "*" any key of a mapping.
  std::string pattern;
  SummaryValue value;
};

// Every leaf of summary.json (lists of plain values are leaves), whether every run has it or not.
const std::vector<SummaryPath>& summary_schema();

// A concrete path ("channels[gyro_z].rms_error", "commands.list[3].status") in the schema's pattern form
// ("channels[].rms_error"); "" when it is malformed (empty key, unbalanced brackets, empty selector).
std::string summary_pattern_of(const std::string& path);

// The schema entry a concrete path names, or nullptr when summary.json never holds it.
const SummaryPath* find_summary_path(const std::string& path);

}  // namespace hil::harness
