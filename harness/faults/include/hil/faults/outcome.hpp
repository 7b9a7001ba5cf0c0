// The outcome of a faulty run against its golden twin (the same scenario and seed without faults):
// masked, detected, detected_and_recovered, sdc, crash or hang, with the first alarm and its latency
// from the fault's start (docs/fault-injection.md, "Outcomes").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/run/run_streams.hpp"

namespace hil::harness {

// What the classification reads of a run: its summary.json, the decoded samples (samples.csv), the
// firmware's status packets (from radio.bin) and the reconstruction (pose.csv).
struct RunOutputs {
  nlohmann::json summary;
  Stream samples;  // fields: sequence, the 7 codes, the 7 values in SI units
  Stream status;   // read_run_streams' status stream
  Stream pose;     // pose.csv
};

// Reads a run folder's outputs (read_run_streams and read_csv_stream); throws std::runtime_error naming
// the file when summary.json is missing or a file is malformed.
RunOutputs read_run_outputs(const std::filesystem::path& run_dir);
// The same with the summary given (a run's, before its summary.json is written).
RunOutputs read_run_outputs_with_summary(const std::filesystem::path& run_dir, const nlohmann::json& summary);

// The criteria's bounds. The defaults are justified in docs/fault-injection.md ("Outcomes").
struct OutcomeTolerance {
  double code_lsb = 2;            // a decoded code within this many LSB of the twin's is the same
  double recovery_window_s = 0.25;  // recovered: within tolerance over at least the last this of the run
  double hang_silence_s = 1.5;    // hang: no sample packet for this long before the twin's stream ends
};

// One alarm the run raised that its twin did not.
struct Alarm {
  std::string kind;  // fault_flag, reset, crc_rejects, sequence_gaps, end_to_end
  std::string what;  // "plausibility", "watchdog reset", "3 CRC rejects (twin 0)"
  double t_s = 0;
};

struct Outcome {
  std::string cls;                      // masked, detected, detected_and_recovered, sdc, crash, hang
  std::optional<Alarm> first_alarm;     // the earliest alarm at or after the fault's start
  std::optional<double> detection_latency_s;  // first_alarm.t_s − fault start
  size_t alarms = 0;                    // every alarm counted
  std::optional<double> first_deviation_t_s, last_deviation_t_s;  // decoded samples beyond tolerance
  size_t samples_compared = 0, samples_deviating = 0, samples_missing = 0;
  double max_code_difference_lsb = 0;
  double pose_angle_difference_deg = 0, pose_displacement_difference_m = 0;  // largest over common times
  double pose_angle_bound_deg = 0, pose_displacement_bound_m = 0;            // what within-tolerance allows
  bool within_tolerance = true;         // the decoded stream and the pose stayed within the bounds
  bool recovered = false;               // within tolerance over the recovery window at the end
  std::string reason;                   // the criterion that decided, in words
};

// Classifies `faulty` against `twin` for a fault starting at fault_start_s (the earliest of the run's
// faults). Pure: the same inputs give the same outcome.
Outcome classify_outcome(const RunOutputs& faulty, const RunOutputs& twin, double fault_start_s,
                         const OutcomeTolerance& tolerance = {});

// summary.json's `outcome` block (docs/fault-injection.md).
nlohmann::json outcome_json(const Outcome& outcome);

// The classes in report order.
const std::vector<std::string>& outcome_classes();

}  // namespace hil::harness
