// A regression suite (`hil test`): scenarios with expectations, each run as its own `hil run` process,
// in parallel, reported as one JUnit file (a case per scenario and per expectation), a Markdown table
// and suite.json, with the exit code of the worst result (docs/testing.md, "Regression suites").
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "hil/regression/expectations.hpp"
#include "hil/report/junit.hpp"

namespace hil::harness {

struct SuiteScenario {
  std::filesystem::path file;
  std::string name;          // the scenario's name: its run folder in the suite's folder
  size_t expectations = 0;
};

struct Suite {
  std::string name;
  std::vector<SuiteScenario> scenarios;  // in the order given, folders sorted by file name
};

// The suite of `inputs`: scenario files, folders (every *.yaml directly in them, by name) and suite
// files (a mapping {suite: NAME, scenarios: [paths relative to it]}). Every scenario is loaded and its
// expectations checked now: throws ConfigError (file, line, field) for the first bad one, and for two
// scenarios of one name.
Suite load_suite(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& profiles_dir);

struct SuiteOptions {
  std::filesystem::path hil;                 // the `hil` executable that runs each scenario
  std::filesystem::path out_dir;             // the suite's folder (written whole at the end)
  bool force = false;
  unsigned jobs = 1;                         // scenarios run at once
  double timeout_s = 600;                    // wall time one scenario may take before it is killed
  std::vector<std::string> run_arguments;    // added to every `hil run` (--transport, --firmware ...)
  // Not empty: the suite runs again with these arguments instead (--firmware BASELINE) into OUT/baseline/,
  // and each scenario's two runs are compared stream by stream (firmware A/B).
  std::vector<std::string> baseline_run_arguments;
  std::function<void(const std::string&)> progress;  // one line per scenario started or finished
};

struct ScenarioOutcome {
  std::string name;
  std::filesystem::path file;
  int exit_code = 0;        // hil run's; 4 when it was killed at the timeout
  std::string result;       // passed, failed (an expectation), node_failed, error, timeout, interrupted
  std::string message;      // the first failure, or the run's error
  double wall_s = 0;
  std::vector<ExpectationResult> expectations;
  // With a baseline: its result, the first divergence of this run from it (diff A = this run, B = the
  // baseline's), and the streams that differ ("" and none when the two are the same).
  std::string baseline_result, baseline_divergence;
  std::vector<std::string> streams_differing;
};

struct SuiteResult {
  std::vector<ScenarioOutcome> outcomes;  // in the suite's order
  int exit_code = 0;                      // the worst of the outcomes' exit codes
};

// Runs every scenario and writes OUT/junit.xml, OUT/summary.md, OUT/suite.json and each scenario's run
// folder OUT/NAME/. Throws std::invalid_argument when OUT exists without `force`.
SuiteResult run_suite(const Suite& suite, const SuiteOptions& options);

// The JUnit document: per scenario a case "run" (failed when the run did not end ok) and one per expectation.
JunitSuite suite_junit(const Suite& suite, const SuiteResult& result);
// The Markdown summary: a table of scenario, result, expectations passed / total, wall time, first failure.
std::string suite_markdown(const Suite& suite, const SuiteResult& result);

// Asks a running run_suite to start no more scenarios (safe from a signal handler); running ones finish.
void request_suite_stop();

}  // namespace hil::harness
