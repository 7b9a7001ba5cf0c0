#include "hil/rig/oven.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hil::rig {

namespace {
void require(bool ok, const std::string& field, const char* rule) {
  if (!ok) throw std::invalid_argument("oven." + field + ": " + rule);
}
double ramp_duration_s(const OvenStage& s, double from_c) {
  return s.kind == OvenStage::Kind::ramp ? std::abs(s.target_c - from_c) / s.rate_c_per_s : 0.0;
}
}  // namespace

OvenProfile::OvenProfile(OvenOptions options) : options_(std::move(options)) {
  const OvenOptions& o = options_;
  require(std::isfinite(o.min_c) && std::isfinite(o.max_c) && o.min_c < o.max_c, "min_c", "must be below max_c");
  require(o.max_rate_c_per_s > 0.0 && std::isfinite(o.max_rate_c_per_s), "max_rate_c_per_s", "must be > 0");
  const auto within = [&o](double c) {
    std::ostringstream m;
    m << "must be within the oven's [" << o.min_c << ", " << o.max_c << "] °C, got " << c;
    return m.str();
  };
  require(o.initial_c >= o.min_c && o.initial_c <= o.max_c, "initial_c", within(o.initial_c).c_str());
  double t = 0.0, from = o.initial_c;
  for (std::size_t k = 0; k < o.stages.size(); ++k) {
    const OvenStage& s = o.stages[k];
    const std::string f = "stages[" + std::to_string(k) + "].";
    require(s.kind == OvenStage::Kind::step || s.kind == OvenStage::Kind::ramp, f + "kind", "must be step or ramp");
    require(std::isfinite(s.target_c) && s.target_c >= o.min_c && s.target_c <= o.max_c, f + "target_c",
            within(s.target_c).c_str());
    if (s.kind == OvenStage::Kind::ramp) {
      require(s.rate_c_per_s > 0.0 && std::isfinite(s.rate_c_per_s), f + "rate_c_per_s", "must be > 0");
      require(s.rate_c_per_s <= o.max_rate_c_per_s, f + "rate_c_per_s", "must not exceed max_rate_c_per_s");
    }
    require(s.hold_s >= 0.0 && std::isfinite(s.hold_s), f + "hold_s", "must be >= 0");
    stage_start_s_.push_back(t);
    stage_from_c_.push_back(from);
    t += ramp_duration_s(s, from) + s.hold_s;
    from = s.target_c;
  }
  duration_s_ = t;
}

OvenSample OvenProfile::at(double t_s) const {
  const auto& stages = options_.stages;
  if (stages.empty() || t_s < 0.0) return {options_.initial_c, 0.0};
  // The last stage started at or before t_s.
  const auto it = std::upper_bound(stage_start_s_.begin(), stage_start_s_.end(), t_s);
  const std::size_t k = static_cast<std::size_t>(std::distance(stage_start_s_.begin(), it)) - 1;
  const OvenStage& s = stages[k];
  const double from = stage_from_c_[k];
  const double tau = t_s - stage_start_s_[k];
  const double ramp_s = ramp_duration_s(s, from);
  if (s.kind == OvenStage::Kind::ramp && tau < ramp_s) {
    const double sign = s.target_c >= from ? 1.0 : -1.0;
    return {from + sign * s.rate_c_per_s * tau, sign * s.rate_c_per_s};
  }
  return {s.target_c, 0.0};
}

OvenOptions oven_staircase(double start_c, double end_c, double step_c, double hold_s, double rate_c_per_s) {
  require(step_c > 0.0 && std::isfinite(step_c), "step_c", "must be > 0");
  require(std::isfinite(start_c) && std::isfinite(end_c), "start_c", "must be finite");
  OvenOptions o;
  o.initial_c = start_c;
  const double sign = end_c >= start_c ? 1.0 : -1.0;
  const int levels = static_cast<int>(std::floor(std::abs(end_c - start_c) / step_c + 1e-9));
  OvenStage first{OvenStage::Kind::step, start_c, rate_c_per_s, hold_s};
  o.stages.push_back(first);
  for (int k = 1; k <= levels; ++k) {
    o.stages.push_back({OvenStage::Kind::ramp, start_c + sign * step_c * k, rate_c_per_s, hold_s});
  }
  if (std::abs(o.stages.back().target_c - end_c) > 1e-9) {
    o.stages.push_back({OvenStage::Kind::ramp, end_c, rate_c_per_s, hold_s});
  }
  return o;
}

}  // namespace hil::rig
