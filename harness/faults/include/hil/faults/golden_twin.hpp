// A faulty run's golden twin: the same scenario and seed without faults, run once and compared with
// every faulty run of that seed (docs/fault-injection.md, "Outcomes").
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "hil/faults/outcome.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::harness {

// The scenario without its faults: what its golden twin runs.
Scenario golden_twin_of(const Scenario& scenario);

// The earliest start of the scenario's faults, in virtual seconds (0 when it has none).
double earliest_fault_start_s(const Scenario& scenario);

// What makes the run whose summary is `twin_summary` not the golden twin of `scenario` (another scenario,
// seed or duration, a run with faults, one that did not end "ok"); "" when it is its twin.
std::string twin_mismatch(const nlohmann::json& twin_summary, const Scenario& scenario);

// The golden twin of `scenario` in `dir`: read when dir holds a run (refused with UsageError naming what
// differs when it is not this scenario's twin), otherwise run first into dir with `options` (out_dir
// replaced, no progress) and then read. Throws NodeFailure when the twin's own run fails.
RunOutputs ensure_golden_twin(const Scenario& scenario, const std::filesystem::path& dir, RunOptions options);

// The outcome block of a finished faulty run (its summary and the data files in `run_folder`) against
// `twin`, read from twin_dir: outcome_json with the twin's folder, seed and the fault's start.
nlohmann::json outcome_of_run(const nlohmann::json& summary, const std::filesystem::path& run_folder,
                              const RunOutputs& twin, const std::filesystem::path& twin_dir, const Scenario& scenario);

}  // namespace hil::harness
