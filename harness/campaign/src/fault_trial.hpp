// A fault campaign's trials: each runs its row's scenario with the fault it draws, on a seed it shares
// with other trials, and is classified against that seed's golden twin, run once into the campaign
// folder's twins/ (docs/fault-injection.md, "Campaigns"). Private to hil_campaign.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/campaign/campaign.hpp"
#include "hil/faults/outcome.hpp"
#include "hil/run/runner.hpp"

namespace hil::harness {

// Fault trial k's twin number: row · seeds + its seed number.
size_t twin_number_of(const CampaignSpec& spec, size_t trial_index);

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

// A fault trial ready to run: its scenario with its fault, its options (its folder, its twin's pose), its
// twin's outputs and its result line so far.
struct FaultTrial {
  size_t index = 0;
  Scenario scenario;
  RunOptions options;
  std::filesystem::path run_dir;
  std::shared_ptr<const RunOutputs> twin;
  nlohmann::json result;
};

// Draws trial k's fault into `scenario` and `result`, and runs or reads its twin (run_fault_trial's
// first half).
FaultTrial prepare_fault_trial(const CampaignSpec& spec, size_t trial_index, Scenario scenario, const RunOptions& options,
                               const std::filesystem::path& campaign_dir, Twins twins, nlohmann::json result);

// Classifies a trial from its folder, written by its run, and removes the folder.
void classify_fault_trial(FaultTrial& trial);

// Runs fault trials of one golden twin (one row, one seed), each branched from a single run of the twin
// at the last quantum before its fault (docs/fault-injection.md, "Prefix reuse"), one after the other; a
// trial that cannot branch runs whole. `options` are the trials' own before prepare_fault_trial. Each
// result line goes to `emit` as soon as it is known. Returns how many trials ran as branches.
size_t run_fault_trials_of_twin(std::vector<FaultTrial> trials, const RunOptions& options,
                              const std::function<void(const nlohmann::json&)>& emit);

// Whether a scenario's faults crash a node (node_crash), which needs the node in its own process.
bool crashes_a_node(const Scenario& scenario);

// The transport a trial runs on: the spec's, but ipc in an inproc campaign for a trial that crashes a
// node (its scenario's faults, the drawn one included; ipc gives the same result lines as inproc).
std::string trial_transport(const CampaignSpec& spec, bool crashes_a_node);

// The command that reruns trial k alone over `transport`, with its outcome against a twin it computes
// (or reuses) in runs/twin-<row>-seed<N>.
std::string reproduction_command(const CampaignSpec& spec, size_t trial_index, const std::string& fault_text,
                                 const std::string& transport);

}  // namespace hil::harness
