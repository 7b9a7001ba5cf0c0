// A scenario's `expect:` block (docs/scenarios.md, "Expectations"): bounds on summary.json's figures by
// path, on a channel's decoded statistics over a time window, and on events (resets, fault flags). Read
// and checked against the summary's schema when the scenario is loaded; evaluated after the run.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/report/junit.hpp"
#include "hil/run/scenario.hpp"

namespace hil::harness {

class Receiver;

// What a value must satisfy; every bound given must hold.
struct Bound {
  std::optional<double> max, min;           // numbers: actual <= max, actual >= min
  std::optional<nlohmann::json> equals;     // a number, text or boolean, compared exactly
  std::vector<std::string> excludes, includes;  // lists of texts: none of / all of these in the list
};

struct Expectation {
  enum class Kind { summary, channel, reset, fault_flag };
  Kind kind = Kind::summary;
  int scenario_line = 0;
  std::string name;    // how it is reported ("radio.sequence_gaps", "gyro_z.rms_error in [1, 2] s")
  std::string path;    // summary: the summary.json path
  std::string channel, statistic;  // channel: its name and mean | min | max | rms_error | max_error
  std::string cause;   // reset: watchdog | software | any
  std::string flag;    // fault_flag: a fault flag name (docs/firmware.md)
  double from_s = 0, to_s = 0;  // channel, reset, fault_flag: the virtual-time window, inclusive
  Bound bound;         // summary, channel
};

struct ExpectationResult {
  std::string name, kind, expected, actual;
  int scenario_line = 0;
  bool passed = false;
};

// The scenario's `expect:` block; none when it has none. Throws ConfigError naming the file, line and
// field for a bad entry, a path summary.json never holds, or a bound that cannot apply to its value.
std::vector<Expectation> load_expectations(const Scenario& scenario);

// Each expectation against the finished run's summary and the receiver's decoded channels.
std::vector<ExpectationResult> evaluate_expectations(const std::vector<Expectation>& expectations,
                                                     const nlohmann::json& summary, const Receiver& receiver);

// "expectations" in summary.json: counts and every result.
nlohmann::json expectations_json(const std::vector<ExpectationResult>& results);
// The results read back from a summary's "expectations" (what `hil test` reports per scenario).
std::vector<ExpectationResult> expectations_from_summary(const nlohmann::json& summary);

// One JUnit case per expectation, classname `scenario`.
std::vector<JunitCase> expectation_cases(const std::string& scenario, const std::vector<ExpectationResult>& results);

// The lines `hil run` prints: a count, then PASS/FAIL, name, expected and actual, one per expectation.
std::string format_expectations(const std::vector<ExpectationResult>& results);

}  // namespace hil::harness
