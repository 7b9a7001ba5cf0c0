// A fault campaign's trials: each runs its row's scenario with the fault it draws, on a seed it shares
// with other trials, and is classified against that seed's golden twin, run once into the campaign
// folder's twins/ (docs/fault-injection.md, "Campaigns"). Private to hil_campaign.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/campaign/campaign.hpp"
#include "hil/run/runner.hpp"

namespace hil::harness {

// The twin numbers (row · seeds + seed number) the trials need, without those campaign_dir/twins holds.
std::vector<size_t> missing_twins(const CampaignSpec& spec, const std::vector<size_t>& trials,
                                  const std::filesystem::path& campaign_dir);

// Runs twin `twin_number` into campaign_dir/twins (when it is not there yet): {"twin": i, "status": ...}.
nlohmann::json run_twin_task(const CampaignSpec& spec, size_t twin_number, const std::filesystem::path& campaign_dir,
                             const RunOptions& options);

// Runs fault trial k on `scenario` (loaded with the trial's seed and duration) and fills its result line:
// the fault, its outcome, the reproduction command. Twins::per_trial runs the twin beside the trial.
void run_fault_trial(const CampaignSpec& spec, size_t trial_index, Scenario scenario, const RunOptions& options,
                     const std::filesystem::path& campaign_dir, Twins twins, nlohmann::json& result);

// The command that reruns trial k alone, with its outcome against a twin it computes (or reuses) in
// runs/twin-<row>-seed<N>.
std::string reproduction_command(const CampaignSpec& spec, size_t trial_index, const std::string& fault_text);

}  // namespace hil::harness
