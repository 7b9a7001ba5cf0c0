#include "hil/faults/golden_twin.hpp"

#include <algorithm>
#include <cmath>

namespace hil::harness {

Scenario golden_twin_of(const Scenario& scenario) {
  Scenario twin = scenario;
  twin.faults.clear();
  return twin;
}

double earliest_fault_start_s(const Scenario& scenario) {
  if (scenario.faults.empty()) return 0;
  int64_t start_ns = scenario.faults.front().fault.start_ns();
  for (const auto& f : scenario.faults) start_ns = std::min(start_ns, f.fault.start_ns());
  return static_cast<double>(start_ns) * 1e-9;
}

std::string twin_mismatch(const nlohmann::json& twin, const Scenario& scenario) {
  if (twin.value("scenario", "") != scenario.name) {
    return "it is a run of scenario '" + twin.value("scenario", "") + "', not '" + scenario.name + "'";
  }
  if (!twin.contains("seed") || !twin["seed"].is_number_unsigned() || twin["seed"].get<uint64_t>() != scenario.seed) {
    return "its seed is " + twin.value("seed", nlohmann::json()).dump() + ", the run's " + std::to_string(scenario.seed);
  }
  const double t_s = twin.value("device_time_s", 0.0);
  if (std::abs(t_s - scenario.duration_s) > 1e-9 * std::max(1.0, scenario.duration_s)) {
    return "it ran " + std::to_string(t_s) + " s, the run " + std::to_string(scenario.duration_s) + " s";
  }
  if (twin.contains("faults") && twin["faults"].is_array() && !twin["faults"].empty()) return "it has faults of its own";
  if (twin.value("status", "") != "ok") return "its status is '" + twin.value("status", "") + "', not 'ok'";
  return "";
}

RunOutputs ensure_golden_twin(const Scenario& scenario, const std::filesystem::path& dir, RunOptions options) {
  if (!std::filesystem::exists(dir / "summary.json")) {
    if (std::filesystem::exists(dir) && !std::filesystem::is_empty(dir)) {
      throw UsageError("--twin: " + dir.string() + " exists but holds no run (no summary.json)");
    }
    std::error_code ignored;  // the run's folder must not exist yet; an empty one is ours to replace
    std::filesystem::remove(dir, ignored);
    options.out_dir = dir;
    options.force = false;
    options.progress = nullptr;
    options.on_summary = nullptr;
    run_scenario(golden_twin_of(scenario), options);
  }
  RunOutputs twin;
  try {
    twin = read_run_outputs(dir);
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("--twin: ") + e.what());
  }
  if (const std::string why = twin_mismatch(twin.summary, scenario); !why.empty()) {
    throw UsageError("--twin: " + dir.string() + " is not the golden twin of this run: " + why);
  }
  return twin;
}

nlohmann::json outcome_of_run(const nlohmann::json& summary, const std::filesystem::path& run_folder,
                              const RunOutputs& twin, const std::filesystem::path& twin_dir, const Scenario& scenario) {
  RunOutputs faulty = read_run_outputs_with_summary(run_folder, summary);
  const double start_s = earliest_fault_start_s(scenario);
  nlohmann::json j = outcome_json(classify_outcome(faulty, twin, start_s));
  j["fault_start_s"] = start_s;
  j["twin"] = twin_dir.string();
  j["twin_seed"] = scenario.seed;
  return j;
}

}  // namespace hil::harness
