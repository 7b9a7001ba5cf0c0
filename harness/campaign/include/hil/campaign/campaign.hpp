// Campaigns (docs/campaigns.md): N seeded trials of one or more scenarios, run by parallel worker
// processes, each trial's result appended and flushed as it ends, resumable, shardable across machines,
// and reported as the paper's tables (ME, Max, SD of the angle and displacement errors) beside the
// paper's values.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/campaign/fault_space.hpp"
#include "hil/run/scenario.hpp"

namespace hil::harness {

class NodeStarter;  // hil/report/child_process.hpp

// The paper's figures for one row of a table (any may be absent).
struct PaperRow {
  std::optional<double> me_angle_deg, max_angle_deg, sd_angle_deg;
  std::optional<double> me_displacement_m, max_displacement_m, sd_displacement_m;
};

// A row whose trials are calibrated units: hil calibrate's faces and rates scenarios, run at each trial's
// seed before the trial (docs/campaigns.md, "Calibrated trials").
struct TrialCalibration {
  std::filesystem::path faces_scenario, rates_scenario;
};

struct CampaignRow {
  std::string name;
  std::filesystem::path scenario_file;
  Scenario scenario;                    // as loaded with the file's own seed (checked, for the report)
  std::optional<double> duration_s;     // the spec's override of the scenario's duration
  std::string angle_error = "geodesic"; // the table's angle: the geodesic orientation error, or "pitch"
                                        // (the sagittal plane of the locomotion tasks, Table IV)
  PaperRow paper;
  std::optional<TrialCalibration> calibration;  // each trial's unit calibrated first
};

// A pass criterion for JUnit: the row's statistic must stay below a bound; or, in a fault campaign, the
// kinds matching `kinds` ("sensor_stuck_at", "adc_sar_bit_stuck_*") must have at most `sdc_at_most` SDC
// trials or a diagnostic coverage of at least `coverage_at_least`.
struct PassCriterion {
  std::string row;
  std::string statistic;  // me_angle_deg, max_angle_deg, sd_angle_deg, me_displacement_m, ...
  double below = 0;
  std::string kinds;      // fault criteria: a kind, or a prefix ending in '*'
  std::optional<double> sdc_at_most, coverage_at_least;
  int line = 0;
};

// One file the campaign reads: the spec, or one its rows' scenarios read (Scenario::input_files).
struct InputHash {
  std::string field;  // "spec", "rows[0].scenario", "rows[0].device.board_layout", ...
  std::filesystem::path file;
  std::string sha256;  // of the file's bytes
};

struct CampaignSpec {
  std::filesystem::path file;
  std::string name, title;
  uint64_t seed = 0;
  uint32_t trials = 0;             // per row
  std::string transport = "inproc";
  double node_timeout_s = 10.0;    // the trials' node timeout: the bound on a hung node's trial
  std::string error_statistic = "max";  // the per-trial error: "max" over the interval, or "final"
  // Every trial also reports the candidate definitions of the paper's displacement figure
  // (hil/analysis/displacement_candidates.hpp), aggregated per row like the errors.
  bool displacement_candidates = false;
  std::vector<CampaignRow> rows;
  std::vector<PassCriterion> pass;
  std::vector<InputHash> inputs;   // every file a trial reads, hashed (what --resume and merge check)
  std::string fingerprint;         // SHA-256 of the inputs' hashes and the rows' overrides
  std::filesystem::path profiles_dir;  // where the scenarios' named profiles are
  std::optional<FaultSpace> faults;    // a fault campaign: each trial draws a fault (docs/fault-injection.md)

  size_t total_trials() const { return rows.size() * trials; }
};

// Throws ConfigError (file, line, field) for a malformed spec or one of its scenarios.
CampaignSpec load_campaign_spec(const std::filesystem::path& file, const std::filesystem::path& profiles_dir);

// Trial k (0-based, over all rows: row = k / trials) runs with this seed: splitmix64 of the campaign
// seed and k, so that a trial's seed depends on nothing but the two.
uint64_t trial_seed(uint64_t campaign_seed, uint64_t trial_index);

// The seed trial k runs with: trial_seed(seed, k), or in a fault campaign the seed of the row's trial
// (k mod trials) mod faults.seeds, which its golden twin shares with every trial of that seed.
uint64_t seed_of_trial(const CampaignSpec& spec, size_t trial_index);

// Where a fault campaign's trials get their golden twins: one per seed, run once and shared (the
// campaign's way), or one per trial, run beside it from t = 0 and removed after (the baseline the
// benchmark measures sharing against; the outcomes are the same).
enum class Twins { shared, per_trial };

// Runs one trial in this process and returns its result line (row, trial, seed, status, errors, radio
// counters, the error series). Never throws for a failed run: the failure is the result. An input file
// that no longer has the spec's hash gives status "input_changed" (and no run).
// A fault campaign's trials classify against golden twins kept in campaign_dir/twins (a temporary folder
// when campaign_dir is empty); an index past the trials, total_trials() + i, runs twin i alone and answers
// {"twin": i, "status": ...}.
// Process nodes are started through `node_starter` when given (a worker's fork servers), else executed.
nlohmann::json run_trial(const CampaignSpec& spec, size_t trial_index, const std::filesystem::path& campaign_dir = {},
                         Twins twins = Twins::shared, NodeStarter* node_starter = nullptr);

// --shard I/N (0-based I < N); or the environment: SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_COUNT, or
// JOB_COMPLETION_INDEX (Kubernetes indexed Jobs) with HIL_SHARD_COUNT. Shard I runs trials k ≡ I mod N.
struct Shard {
  size_t index = 0, count = 1;
};
Shard parse_shard(const std::string& text);  // throws UsageError
std::optional<Shard> shard_from_environment();
std::vector<size_t> trials_of_shard(size_t total, const Shard& shard);

struct CampaignOptions {
  std::filesystem::path out_dir;
  int jobs = 1;
  bool resume = false;
  bool force = false;
  Shard shard;
  std::filesystem::path worker_executable;  // `hil`, started as `hil campaign-worker SPEC [--profiles DIR]`
  std::filesystem::path profiles_dir;       // passed on to the workers when not empty
  bool progress_bar = false;                // a terminal: one redrawn line; otherwise plain lines
  Twins twins = Twins::shared;              // a fault campaign's golden twins
  bool exec_nodes = false;                  // every node process executed anew, not cloned by a fork server
  // A fault campaign's trials of one golden twin branch from one run of it at their faults' quanta
  // (--prefix-reuse, docs/fault-injection.md "Prefix reuse"); false: every trial runs from t = 0.
  bool prefix_reuse = false;
};

struct CampaignOutcome {
  size_t trials_run = 0, trials_skipped = 0, trials_failed = 0;
  bool interrupted = false;
  bool passed = true;  // every pass criterion held (true when there are none)
};

// Locks out_dir, runs the shard's trials that results.jsonl does not hold yet, then writes the report.
// Throws UsageError when out_dir is locked, exists without --resume/--force, is not a campaign folder,
// or belongs to another spec, input file or shard; std::runtime_error naming the file when a write fails.
CampaignOutcome run_campaign(const CampaignSpec& spec, const CampaignOptions& options);

// `hil campaign-worker SPEC`: reads trial indices from stdin, one per line, answers one JSON line each;
// every answer is "input_changed" when the spec's fingerprint is not the parent's `expected_fingerprint`.
// Its nodes are cloned by fork servers unless `exec_nodes`.
int campaign_worker(const CampaignSpec& spec, const std::string& expected_fingerprint,
                    const std::filesystem::path& campaign_dir = {}, Twins twins = Twins::shared, bool exec_nodes = false);

// Reads every results.jsonl of the shard folders and writes the report of their union into out_dir;
// refuses folders of different specs or inputs, running ones, and two different results for a trial;
// keeps one of identical duplicates and reports how many it dropped.
CampaignOutcome merge_campaigns(const CampaignSpec& spec, const std::vector<std::filesystem::path>& shard_dirs,
                                const std::filesystem::path& out_dir, bool force);

}  // namespace hil::harness
