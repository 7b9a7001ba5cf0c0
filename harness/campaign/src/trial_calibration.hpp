// A campaign row's per-trial calibration (docs/campaigns.md, "Calibrated trials"): each trial's unit is
// calibrated through the loop (hil calibrate's faces and rates) before it runs. Private to hil_campaign.
#pragma once

#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "hil/campaign/campaign.hpp"
#include "hil/run/scenario.hpp"
#include "hil/run/yaml_fields.hpp"

namespace hil::harness {

// Reads a row's `calibrate: {faces, rates}` (paths relative to the spec), checks that both are calibration
// scenarios of the row's unit (its profile and board layout); a bad one is a file:line:field error.
std::optional<TrialCalibration> read_trial_calibration(Fields& row_fields, const std::filesystem::path& spec_file,
                                                        const std::filesystem::path& profiles_dir, const Scenario& row_scenario);

// Calibrates the unit of `seed` into a temporary folder, points `scenario` at its nvm.bin and
// calibration.json, and returns the folder (removed by the caller after the run) with the cost in `result`.
std::filesystem::path calibrate_trial_unit(const TrialCalibration& calibration, const std::filesystem::path& profiles_dir,
                                           uint64_t seed, size_t trial_index, Scenario& scenario, nlohmann::json& result);

}  // namespace hil::harness
