#include "trial_calibration.hpp"

#include <unistd.h>

#include <chrono>

#include "hil/calibrate/calibrate.hpp"

namespace hil::harness {

std::optional<TrialCalibration> read_trial_calibration(Fields& r, const std::filesystem::path& spec_file,
                                                        const std::filesystem::path& profiles_dir, const Scenario& row_scenario) {
  if (!r.has("calibrate")) return std::nullopt;
  Fields c = r.child("calibrate");
  TrialCalibration calibration;
  for (auto [key, path] : {std::pair{"faces", &calibration.faces_scenario}, std::pair{"rates", &calibration.rates_scenario}}) {
    const YAML::Node at = c.raw(key);
    *path = spec_file.parent_path() / c.required<std::string>(key);
    if (!std::filesystem::is_regular_file(*path)) c.fail(at, c.name(key), "no scenario file " + path->string());
    const Scenario s = load_scenario(*path, profiles_dir);
    // The calibration must describe the trial's unit: the same profile (with its board layout) at any seed.
    if (s.profile.SerializeAsString() != row_scenario.profile.SerializeAsString()) {
      c.fail(at, c.name(key), path->string() + " describes another unit (profile or board layout) than the row's scenario");
    }
  }
  c.finish();
  return calibration;
}

std::filesystem::path calibrate_trial_unit(const TrialCalibration& calibration, const std::filesystem::path& profiles_dir,
                                           uint64_t seed, size_t trial_index, Scenario& scenario, nlohmann::json& result) {
  CalibrateOptions options;
  options.faces_scenario = calibration.faces_scenario;
  options.rates_scenario = calibration.rates_scenario;
  options.profiles_dir = profiles_dir;
  options.seed = seed;  // the trial's unit
  options.out_dir = std::filesystem::temp_directory_path() /
                    ("hil-trial-calibration-" + std::to_string(::getpid()) + "-" + std::to_string(trial_index));
  options.force = true;
  const auto start = std::chrono::steady_clock::now();
  run_calibration(options);
  result["calibration_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  scenario.firmware.nvm = FirmwareScenario::Nvm::file;
  scenario.firmware.nvm_file = options.out_dir / "nvm.bin";
  scenario.calibration_file = options.out_dir / "calibration.json";
  return options.out_dir;
}

}  // namespace hil::harness
