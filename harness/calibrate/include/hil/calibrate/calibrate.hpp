// `hil calibrate`: the calibration procedures of paper section II.D run through the whole loop on one unit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "hil/analysis/calibration.hpp"

namespace hil::harness {

// `hil calibrate`: the calibration procedures of II.D run through the whole loop on one unit (one device
// profile, one seed): the static faces → C_A, the constant rates → C_RG, the oven (optional) → the thermal
// table of gyro offsets. Writes into out_dir: the three runs' folders (faces/, rates/, oven/),
// calibration.json, nvm.bin (the firmware's NVM image: calibration and thermal table), calibration.txt
// and summary.json; the folder appears whole or not at all.
struct CalibrateOptions {
  std::filesystem::path faces_scenario, rates_scenario, oven_scenario;  // oven empty: the profile's nominal table
  std::filesystem::path profiles_dir;
  std::optional<uint64_t> seed;        // the unit: overrides the scenarios' seed
  std::filesystem::path out_dir;
  bool force = false;
  int thermal_rows = 16;               // the firmware's table holds up to 16
};

struct CalibrateOutcome {
  CalibrationResult result;
  nlohmann::json summary;
  std::string table;  // the characteristics beside the paper's, as printed
};

CalibrateOutcome run_calibration(const CalibrateOptions& options);

}  // namespace hil::harness
