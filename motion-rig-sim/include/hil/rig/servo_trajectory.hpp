// The servo's achieved motion over a whole run, computed once and reused: the same law and servo
// parameters give the same trajectory, bit for bit, so the trials of a campaign share it (in memory
// within a process, and through a content-addressed cache folder across processes).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hil/rig/servo.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::rig {

// The servo axis of a rig configuration: the rotary table for a rotation, the linear carriage for a
// translation, with the library's defaults replaced by the configuration's servo fields. Throws
// std::invalid_argument naming the field ("rig.servo.gear_ratio: must be > 0",
// "rig.servo: only rotation and translation laws run on the servo").
ServoOptions servo_options_for(const hil::v1::RigConfig& config);

// The library's defaults (default_rotary_servo, default_linear_servo) as the frame's RigServo, enabled
// false: what a scenario's `rig:` section starts from.
hil::v1::RigServo default_rig_servo();
// One axis of a combined law (MOTION_KIND_COMBINED) as a configuration of its own: the rotation about
// `axis` or the translation along `translation_axis`. Other kinds are returned as they are.
hil::v1::RigConfig single_axis_config(const hil::v1::RigConfig& config, AxisKind axis);
// The configuration's law as the servo's input (output units: rad or m).
AxisLaw axis_law_for(const hil::v1::MotionLaw& law);
// Rejects a law the servo cannot follow (field "motion.rate" / "motion.acceleration", via
// check_law_within_reach) over its first period; a combined law, each of its axes.
void check_servo_reach(const hil::v1::RigConfig& config);

// The achieved motion on the configuration's sample grid, sample k at k·period_ns.
struct ServoTrajectory {
  std::string key;            // every input that shapes the trajectory, as text
  std::int64_t period_ns = 0;
  std::vector<double> position, rate, acceleration;  // output units
  std::size_t size() const { return position.size(); }
};

// Text that names every input of the trajectory (law, servo options, grid, model version); two
// configurations with the same key have the same trajectory.
std::string servo_trajectory_key(const hil::v1::RigConfig& config);
// A short name for the key (64-bit FNV-1a in hex): the cache file's name. The file holds the whole key
// and is used only when it matches.
std::string servo_trajectory_file_name(const std::string& key);

struct TrajectoryCacheStats {
  enum class Source { computed, memory, file } source = Source::computed;
  std::filesystem::path file;  // the cache file read or written, if any
  double compute_wall_s = 0;   // 0 unless computed here
};

// Computes the trajectory for samples 0..ceil(end_ns/period) from scratch.
std::shared_ptr<const ServoTrajectory> compute_servo_trajectory(const hil::v1::RigConfig& config, std::int64_t end_ns);

// The trajectory covering [0, end_ns], built as the run asks for it: found whole in this process's
// memory or in cache_dir (when not empty), else computed quantum by quantum (so that no single step
// of the node takes long) and stored in both once it reaches end_ns. A cache file that is
// unreadable, truncated or holds another key is ignored and rewritten.
class ServoTrajectoryBuilder {
 public:
  ServoTrajectoryBuilder(const hil::v1::RigConfig& config, std::int64_t end_ns, std::filesystem::path cache_dir);
  ~ServoTrajectoryBuilder();
  // Makes every sample at or before min(t_ns, end_ns) available.
  void extend_to(std::int64_t t_ns);
  const ServoTrajectory& trajectory() const { return *trajectory_; }
  std::shared_ptr<const ServoTrajectory> shared() const { return trajectory_; }
  const TrajectoryCacheStats& stats() const { return stats_; }

 private:
  std::int64_t end_ns_;
  std::int64_t needed_;
  std::filesystem::path cache_dir_;
  std::shared_ptr<ServoTrajectory> trajectory_;
  std::unique_ptr<ServoAxis> axis_;  // while computing
  TrajectoryCacheStats stats_;
};

// The whole trajectory at once (a builder extended to end_ns).
std::shared_ptr<const ServoTrajectory> servo_trajectory(const hil::v1::RigConfig& config, std::int64_t end_ns,
                                                        const std::filesystem::path& cache_dir,
                                                        TrajectoryCacheStats* stats = nullptr);
// Forgets the in-memory copies (tests of the file cache).
void clear_servo_trajectory_memory();

}  // namespace hil::rig
