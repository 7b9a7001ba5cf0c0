#include "fault_trial.hpp"

#include <unistd.h>

#include <algorithm>
#include <deque>
#include <iostream>
#include <memory>
#include <set>

#include "hil/faults/golden_twin.hpp"
#include "hil/report/output_folder.hpp"
#include "hil/run/fault_section.hpp"

namespace hil::harness {
namespace {

std::string twin_name(const CampaignSpec& spec, size_t row, uint64_t seed) {
  return spec.rows[row].name + "-seed" + std::to_string(seed);
}

std::filesystem::path twins_dir(const std::filesystem::path& campaign_dir) {
  if (!campaign_dir.empty()) return campaign_dir / "twins";
  return std::filesystem::temp_directory_path() / ("hil-campaign-twins-" + std::to_string(::getpid()));
}

// Twin i's folder: twins/<row>-seed<N>.
std::filesystem::path twin_folder(const CampaignSpec& spec, size_t twin_number, const std::filesystem::path& campaign_dir) {
  const size_t row = twin_number / spec.faults->seeds;
  const uint64_t seed = seed_of_trial(spec, row * spec.trials + twin_number % spec.faults->seeds);
  return twins_dir(campaign_dir) / twin_name(spec, row, seed);
}

// The row's scenario at the twin's seed and the campaign's duration, without faults.
Scenario twin_scenario(const CampaignSpec& spec, size_t twin_number) {
  const size_t row_index = twin_number / spec.faults->seeds;
  const CampaignRow& row = spec.rows[row_index];
  Scenario s = load_scenario(row.scenario_file, spec.profiles_dir,
                             seed_of_trial(spec, row_index * spec.trials + twin_number % spec.faults->seeds));
  if (row.duration_s) s.duration_s = *row.duration_s;
  return golden_twin_of(s);
}

// Runs the twin into a folder of its own beside its final name and renames it into place: two workers
// that run the same twin at once (a twin phase that failed) both finish, and one folder stays.
void run_twin_into(const Scenario& twin, const std::filesystem::path& dir, RunOptions options) {
  std::filesystem::create_directories(dir.parent_path());
  const auto staged = dir.parent_path() / ("." + dir.filename().string() + ".run-" + std::to_string(::getpid()));
  std::error_code ignored;
  std::filesystem::remove_all(staged, ignored);
  options.out_dir = staged;
  options.force = false;
  options.on_summary = nullptr;
  options.progress = nullptr;
  run_scenario(twin, options);
  std::error_code renamed;
  std::filesystem::rename(staged, dir, renamed);
  if (renamed) std::filesystem::remove_all(staged, ignored);  // another worker's is there: the same bits
}

// The shared twins' outputs this worker has read: every trial of a seed is classified against the same
// twin, so each is parsed once, not once per trial. A twin folder is written whole and renamed into place,
// never changed after; the key still holds summary.json's size and time, so that a folder run again (a
// test, a deleted campaign run anew) is read anew. Bounded in records (a few 60-s twins), oldest out first.
std::shared_ptr<const RunOutputs> shared_twin_outputs(const std::filesystem::path& dir) {
  constexpr size_t kRecordsKept = 200'000;
  struct Entry {
    std::string key;
    std::shared_ptr<const RunOutputs> outputs;
    size_t records = 0;
  };
  thread_local std::deque<Entry> cache;
  const auto summary = dir / "summary.json";
  const std::string key = std::filesystem::absolute(dir).lexically_normal().string() + "|" +
                          std::to_string(std::filesystem::file_size(summary)) + "|" +
                          std::to_string(std::filesystem::last_write_time(summary).time_since_epoch().count());
  for (const Entry& e : cache) {
    if (e.key == key) return e.outputs;
  }
  auto outputs = std::make_shared<const RunOutputs>(read_run_outputs(dir));
  const size_t records = outputs->samples.records.size() + outputs->status.records.size() + outputs->pose.records.size();
  size_t kept = records;
  for (const Entry& e : cache) kept += e.records;
  while (!cache.empty() && kept > kRecordsKept) {
    kept -= cache.front().records;
    cache.pop_front();
  }
  cache.push_back({key, outputs, records});
  return outputs;
}

}  // namespace

size_t twin_number_of(const CampaignSpec& spec, size_t trial_index) {
  const size_t row = trial_index / spec.trials, in_row = trial_index % spec.trials;
  return row * spec.faults->seeds + in_row % spec.faults->seeds;
}

std::vector<size_t> missing_twins(const CampaignSpec& spec, const std::vector<size_t>& trials,
                                  const std::filesystem::path& campaign_dir) {
  std::set<size_t> needed;
  for (size_t k : trials) needed.insert(twin_number_of(spec, k));
  std::vector<size_t> missing;
  for (size_t i : needed) {
    if (!std::filesystem::exists(twin_folder(spec, i, campaign_dir) / "summary.json")) missing.push_back(i);
  }
  return missing;
}

nlohmann::json run_twin_task(const CampaignSpec& spec, size_t twin_number, const std::filesystem::path& campaign_dir,
                             const RunOptions& options) {
  nlohmann::json answer = {{"twin", twin_number}};
  try {
    const auto dir = twin_folder(spec, twin_number, campaign_dir);
    if (!std::filesystem::exists(dir / "summary.json")) run_twin_into(twin_scenario(spec, twin_number), dir, options);
    answer["status"] = "ok";
  } catch (const std::exception& e) {
    answer["status"] = "failed";
    answer["error"] = e.what();
  }
  return answer;
}

bool crashes_a_node(const Scenario& scenario) {
  return std::any_of(scenario.faults.begin(), scenario.faults.end(),
                     [](const ScenarioFault& f) { return f.kind == "node_crash"; });
}

std::string trial_transport(const CampaignSpec& spec, bool crashes_a_node) {
  return spec.transport == "inproc" && crashes_a_node ? "ipc" : spec.transport;
}

std::string reproduction_command(const CampaignSpec& spec, size_t trial_index, const std::string& fault_text,
                                 const std::string& transport) {
  const size_t row_index = trial_index / spec.trials;
  const CampaignRow& row = spec.rows[row_index];
  const uint64_t seed = seed_of_trial(spec, trial_index);
  std::string command = "hil run " + row.scenario_file.lexically_normal().string() + " --seed " + std::to_string(seed);
  if (row.duration_s) command += " --duration " + format_number(*row.duration_s);
  command += " --transport " + transport;
  if (spec.node_timeout_s != 10.0) command += " --node-timeout-s " + format_number(spec.node_timeout_s);
  // A folder per trial: two trials of one seed rerun one after the other must not meet in the default
  // runs/<scenario>-seed<N>.
  command += " --fault '" + fault_text + "' --twin runs/twin-" + twin_name(spec, row_index, seed) + " --out runs/" +
             spec.name + "-trial" + std::to_string(trial_index);
  return command;
}

FaultTrial prepare_fault_trial(const CampaignSpec& spec, size_t trial_index, Scenario scenario, const RunOptions& options,
                               const std::filesystem::path& campaign_dir, Twins twins, nlohmann::json result) {
  FaultTrial trial;
  trial.index = trial_index;
  const size_t in_row = trial_index % spec.trials;
  const std::string fault = trial_fault_text(*spec.faults, spec.seed, trial_index, in_row);
  result["fault"] = fault;
  result["fault_kind"] = fault.substr(5, fault.find(',') - 5);  // "kind=K,..."
  result["seed_index"] = in_row % spec.faults->seeds;
  result["fault_draw"] = spec.faults->exhaustive ? nlohmann::json({{"exhaustive_index", in_row / spec.faults->seeds}})
                                                 : nlohmann::json({{"stream", fault_draw_stream(trial_index)}});
  add_fault_text(scenario, fault);
  const std::string transport = trial_transport(spec, crashes_a_node(scenario));
  result["reproduce"] = reproduction_command(spec, trial_index, fault, transport);

  // The faulty run's folder (and a twin of its own) lives only until it is classified.
  const auto scratch = campaign_dir.empty()
                           ? std::filesystem::temp_directory_path() / ("hil-campaign-trials-" + std::to_string(::getpid()))
                           : campaign_dir / "trials-scratch";
  trial.run_dir = scratch / ("trial-" + std::to_string(trial_index));
  std::error_code ignored;
  std::filesystem::remove_all(trial.run_dir, ignored);

  const size_t twin_number = twin_number_of(spec, trial_index);
  const auto shared_twin_dir = twin_folder(spec, twin_number, campaign_dir);
  const auto twin_dir = twins == Twins::shared ? shared_twin_dir : scratch / ("trial-" + std::to_string(trial_index) + "-twin");
  if (twins == Twins::per_trial) std::filesystem::remove_all(twin_dir, ignored);
  if (!std::filesystem::exists(twin_dir / "summary.json")) run_twin_into(golden_twin_of(scenario), twin_dir, options);
  // The naive baseline reads its own twin every time; shared twins are read once per worker.
  trial.twin = twins == Twins::shared ? shared_twin_outputs(twin_dir)
                                      : std::make_shared<const RunOutputs>(read_run_outputs(twin_dir));
  if (twins == Twins::per_trial) std::filesystem::remove_all(twin_dir, ignored);
  result["twin"] = "twins/" + shared_twin_dir.filename().string();  // the same line either way
  std::filesystem::create_directories(trial.run_dir.parent_path());
  trial.options = options;
  if (transport != spec.transport) trial.options.transport = hil::transport::Kind::ipc;
  trial.options.out_dir = trial.run_dir;
  trial.options.force = false;
  // A trial whose decoded scans and truth are its twin's has the twin's pose: copied, not recomputed
  // (the naive baseline recomputes it).
  if (twins == Twins::shared) trial.options.pose_twin_dir = twin_dir;
  trial.scenario = std::move(scenario);
  trial.result = std::move(result);
  return trial;
}

void classify_fault_trial(FaultTrial& trial) {
  nlohmann::json& result = trial.result;
  std::error_code ignored;
  const RunOutputs mine = read_run_outputs(trial.run_dir);
  if (mine.summary.value("status", "") == "fault_not_confirmed") {
    // A fault that never took effect has no outcome: counting it as masked would inflate the coverage.
    result["status"] = "fault_not_confirmed";
    result["error"] = "a node went past the fault's start without confirming it (summary.json fault_errors)";
    std::filesystem::remove_all(trial.run_dir, ignored);
    return;
  }
  nlohmann::json outcome = outcome_json(classify_outcome(mine, *trial.twin, earliest_fault_start_s(trial.scenario)));
  outcome["fault_start_s"] = earliest_fault_start_s(trial.scenario);
  result["outcome"] = outcome;
  result["run_status"] = mine.summary.value("status", "unknown");
  result["device_time_s"] = mine.summary.value("device_time_s", 0.0);
  result["faults_applied"] = mine.summary.value("faults", nlohmann::json::array());
  const auto& r = mine.summary.value("radio", nlohmann::json::object());
  result["radio"] = {{"packets_sent", r.value("packets_sent", 0)},
                     {"packets_received", r.value("packets_received", 0)},
                     {"crc_rejected", r.value("crc_rejected", 0)},
                     {"sequence_gaps", r.value("sequence_gaps", 0)},
                     {"accounted", r.value("accounted", false)}};
  result["status"] = "ok";  // classified: the outcome is the trial's result, a crash among them
  std::filesystem::remove_all(trial.run_dir, ignored);
}

void run_whole_fault_trial(FaultTrial& trial) {
  try {
    run_scenario(trial.scenario, trial.options);
  } catch (const NodeFailure&) {
    // The folder is written (status "failed"): a crash or a hang, classified below.
  }
  classify_fault_trial(trial);
}

void run_fault_trial(const CampaignSpec& spec, size_t trial_index, Scenario scenario, const RunOptions& options,
                     const std::filesystem::path& campaign_dir, Twins twins, nlohmann::json& result) {
  FaultTrial trial = prepare_fault_trial(spec, trial_index, std::move(scenario), options, campaign_dir, twins, std::move(result));
  run_whole_fault_trial(trial);
  result = std::move(trial.result);
}

size_t run_fault_trials_of_twin(std::vector<FaultTrial> trials, const RunOptions& options,
                                const std::function<void(const nlohmann::json&)>& emit) {
  // Each trial's branch point, the trials that have one in the order of it.
  std::vector<std::pair<int64_t, size_t>> branch_points;
  for (size_t i = 0; i < trials.size(); ++i) {
    if (const auto t_ns = branch_point_ns(trials[i].scenario, trials[i].options)) {
      branch_points.emplace_back(*t_ns, i);
    } else {
      run_whole_fault_trial(trials[i]);
      emit(trials[i].result);
    }
  }
  if (branch_points.empty()) return 0;
  std::stable_sort(branch_points.begin(), branch_points.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  BranchPlan plan;
  std::vector<bool> ended(trials.size(), false);
  for (const auto& [t_ns, i] : branch_points) {
    FaultTrial* trial = &trials[i];
    plan.branches.push_back({t_ns, trial->scenario, trial->options, [trial] {
                               classify_fault_trial(*trial);  // in the branch's process, its folder written
                               return trial->result.dump();
                             }});
  }
  size_t branched = 0;
  plan.on_branch_end = [&](size_t index, const BranchEnd& end) {
    FaultTrial& trial = trials[branch_points[index].second];
    ended[branch_points[index].second] = true;
    ++branched;
    if (end.report) {
      emit(nlohmann::json::parse(*end.report));
      return;
    }
    std::error_code ignored;
    std::filesystem::remove_all(trial.run_dir, ignored);
    remove_stale_partials(trial.run_dir.parent_path());  // the folder a killed branch was writing
    nlohmann::json result = trial.result;
    result["status"] = "failed";
    result["error"] = "the trial's branch failed: " + end.failure;
    emit(result);
  };
  const Scenario& first = trials[branch_points.front().second].scenario;
  plan.branch_wall_limit_s = 60 + 10 * (first.duration_s + options.node_timeout_s);
  // The twin's run that the trials branch from, in a folder of its own that it removes.
  RunOptions shared = options;
  shared.out_dir = trials.front().run_dir.parent_path() /
                   ("prefix-trial-" + std::to_string(trials[branch_points.front().second].index));
  shared.force = true;
  shared.pose_twin_dir.clear();
  try {
    run_branches(golden_twin_of(first), shared, plan);
  } catch (const std::exception& e) {
    std::cerr << "campaign: the run shared by " << branch_points.size() << " trials failed (" << e.what()
              << "); the trials it had not ended run whole\n";
    for (const auto& [t_ns, i] : branch_points) {
      if (ended[i]) continue;
      run_whole_fault_trial(trials[i]);
      emit(trials[i].result);
    }
  }
  return branched;
}

}  // namespace hil::harness
