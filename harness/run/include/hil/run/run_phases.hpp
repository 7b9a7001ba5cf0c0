// What each phase of a run cost in wall time, and the run's two real-time figures: the lockstep loop's
// (`realtime_factor`, device seconds per second of node start-up and stepping) and the whole run's
// (`run_realtime_factor`, up to the summary, as a user waiting for the process sees it).
#pragma once

#include <chrono>
#include <cstdint>

#include <nlohmann/json.hpp>

namespace hil::harness {

struct RunPhases {
  using Clock = std::chrono::steady_clock;
  Clock::time_point start = Clock::now();
  Clock::time_point loop_end;            // nodes started, stepped to the end and stopped; data files closed
  double reconstruction_s = 0;           // the pose reconstruction and its comparison with the truth
  double pose_outputs_s = 0;             // pose.csv, pose.svg, pose.png
};

// Adds "phases" {loop_s, reconstruction_s, pose_outputs_s, other_analysis_and_outputs_s, total_s} and
// "run_wall_time_s", "run_realtime_factor" to the summary; `now` ends the run's clock.
void report_phases(const RunPhases& phases, int64_t device_time_ns, RunPhases::Clock::time_point now,
                   nlohmann::json& summary);

}  // namespace hil::harness
