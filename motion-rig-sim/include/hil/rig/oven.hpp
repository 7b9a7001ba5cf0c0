// The oven: a temperature profile applied to the device, as steps and ramps (paper II.A: the tuning
// table of the thermal zeroing is compiled in a controlled oven; II.E: temperature varies at 0.02 °C/s).
// The profile is the device's temperature (no thermal lag of the unit is modelled here).
#pragma once

#include <string>
#include <vector>

namespace hil::rig {

struct OvenStage {
  enum class Kind { step, ramp };
  Kind kind = Kind::ramp;
  double target_c = 25.0;
  double rate_c_per_s = 0.02;  // ramp only, magnitude (paper II.E)
  double hold_s = 0.0;         // at target after the step or ramp
};

struct OvenOptions {
  double initial_c = 25.0;
  std::vector<OvenStage> stages;
  // Chamber range (assumption: a laboratory oven and the parts' commercial range, 0..70 °C).
  double min_c = 0.0;
  double max_c = 70.0;
  double max_rate_c_per_s = 1.0;
};

struct OvenSample {
  double temperature_c = 0;
  double rate_c_per_s = 0;
};

class OvenProfile {
 public:
  // Throws std::invalid_argument naming the field, e.g. "oven.stages[2].rate_c_per_s: must be > 0".
  explicit OvenProfile(OvenOptions options);

  // Right-continuous: a step applies at its start time; before 0 the initial temperature, after the
  // end the last target.
  OvenSample at(double t_s) const;
  double duration_s() const { return duration_s_; }
  // Start time of each stage.
  const std::vector<double>& stage_start_s() const { return stage_start_s_; }
  const OvenOptions& options() const { return options_; }

 private:
  OvenOptions options_;
  std::vector<double> stage_start_s_;
  std::vector<double> stage_from_c_;
  double duration_s_ = 0;
};

// A staircase for a tuning table: from start_c to end_c in steps of step_c, ramped at rate_c_per_s,
// each level held hold_s.
OvenOptions oven_staircase(double start_c, double end_c, double step_c, double hold_s, double rate_c_per_s = 0.02);

}  // namespace hil::rig
