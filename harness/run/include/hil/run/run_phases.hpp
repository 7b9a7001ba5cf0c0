// What each phase of a run cost in wall time, and the run's two real-time figures: the lockstep loop's
// (`realtime_factor`, device seconds per second of node start-up and stepping) and the whole run's
// (`run_realtime_factor`, up to the summary, as a user waiting for the process sees it).
#pragma once

#include <chrono>
#include <cstdint>

#include <nlohmann/json.hpp>

namespace hil::harness {

// Processor seconds (user + system) of getrusage's `who`: RUSAGE_SELF (this process's threads) or
// RUSAGE_CHILDREN (every descendant waited for, each level reaping the one below).
double cpu_seconds_of(int who);
// Both: this process and its children that have ended.
double process_cpu_s();

struct RunPhases {
  using Clock = std::chrono::steady_clock;
  Clock::time_point start = Clock::now();
  double cpu_start_s = process_cpu_s();
  Clock::time_point loop_end;            // nodes started, stepped to the end and stopped; data files closed
  double loop_cpu_s = 0;                 // processor seconds to loop_end: the harness, in-process nodes,
                                         // and node processes (reaped by then)
  int64_t device_start_ns = 0;           // the device time the clocks start at: 0, or a branch's quantum
  double reconstruction_s = 0;           // the pose reconstruction and its comparison with the truth
  double pose_outputs_s = 0;             // pose.csv, pose.svg, pose.png

  // The device seconds from device_start_ns to `t_ns`: what the real-time factors count.
  double device_s(int64_t t_ns) const { return static_cast<double>(t_ns - device_start_ns) * 1e-9; }
};

// Adds "phases" {loop_s, reconstruction_s, pose_outputs_s, other_analysis_and_outputs_s, total_s,
// loop_cpu_s, total_cpu_s} and
// "run_wall_time_s", "run_realtime_factor" (over the device seconds from device_start_ns) to the summary;
// `now` ends the run's clock.
void report_phases(const RunPhases& phases, int64_t device_time_ns, RunPhases::Clock::time_point now,
                   nlohmann::json& summary);

}  // namespace hil::harness
