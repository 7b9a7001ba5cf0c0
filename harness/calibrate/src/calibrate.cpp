#include "hil/calibrate/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "hil/device/analog_chain.hpp"
#include "hil/radio/nvm_image.hpp"
#include "hil/report/file_io.hpp"
#include "hil/report/output_folder.hpp"
#include "hil/rig/truth_source.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::harness {

namespace {

struct LoadedRun {
  Scenario scenario;
  RunResult run;
};

LoadedRun run_one(LoadedRun r, const std::filesystem::path& file, const std::filesystem::path& dir,
                  const std::optional<std::filesystem::path>& nvm_image = std::nullopt) {
  if (nvm_image) {
    r.scenario.firmware.nvm = FirmwareScenario::Nvm::file;
    r.scenario.firmware.nvm_file = *nvm_image;
  }
  RunOptions run;
  run.transport = hil::transport::Kind::inproc;  // the same bits as ipc/tcp, faster
  run.out_dir = dir;
  run.scenario_file_label = file.filename().string();
  run.keep_decoded = true;  // averaged over the schedule's windows
  r.run = run_scenario(r.scenario, run);
  if (r.run.summary.value("status", "") != "ok") {
    throw std::runtime_error(file.string() + ": the calibration run ended " + r.run.summary.value("status", "?"));
  }
  return r;
}

hil::rig::PlacedCalibrationSchedule schedule_of(const LoadedRun& r, const std::filesystem::path& file, const char* kind) {
  auto placed = hil::rig::calibration_schedule_for(r.scenario.rig);
  const auto expected = std::string(kind) == "faces" ? hil::v1::MOTION_KIND_CALIBRATION_FACES : hil::v1::MOTION_KIND_CALIBRATION_RATES;
  if (!placed || r.scenario.rig.law().kind() != expected) {
    throw ConfigError(file, 1, "motion.kind", std::string("a calibration scenario of kind calibration_") + kind + " is needed here");
  }
  return *placed;
}

// The windows are in schedule time; the schedule starts at the law's start_time_s.
std::vector<hil::rig::CalibrationSegment> shifted(const hil::rig::PlacedCalibrationSchedule& p) {
  std::vector<hil::rig::CalibrationSegment> segments = p.schedule.segments();
  for (auto& s : segments) s.start_s += p.start_time_s;
  return segments;
}

// The thermal table from a still unit in the oven, zeroing off: each gyro's offset at the sensor (volts,
// vs the nominal null) against the unit's own LM335 reading, averaged in rows of equal width.
std::vector<NvmThermalRow> thermal_table(const DecodedImu& d, const hil::v1::DeviceProfile& profile, int rows) {
  if (d.temperature_c.size() != d.t_s.size() || d.t_s.empty()) throw std::runtime_error("oven run: no decoded scans");
  std::array<double, 3> sensitivity{};
  for (const auto& c : profile.channels()) {
    const int axis = static_cast<int>(c.axis()) - 1;
    if (c.kind() == hil::v1::CHANNEL_KIND_GYROSCOPE && axis >= 0 && axis < 3) sensitivity[static_cast<size_t>(axis)] = c.sensitivity_v_per_unit();
  }
  const auto [lo_it, hi_it] = std::minmax_element(d.temperature_c.begin(), d.temperature_c.end());
  const double lo = *lo_it, hi = *hi_it;
  if (!(hi - lo > 0.5)) throw std::runtime_error("oven run: the unit's temperature moved less than 0.5 °C: no table");
  std::vector<double> sum_t(static_cast<size_t>(rows), 0.0);
  std::vector<Eigen::Vector3d> sum_w(static_cast<size_t>(rows), Eigen::Vector3d::Zero());
  std::vector<size_t> n(static_cast<size_t>(rows), 0);
  for (size_t k = 0; k < d.t_s.size(); ++k) {
    const auto row = static_cast<size_t>(std::min(rows - 1, static_cast<int>((d.temperature_c[k] - lo) / (hi - lo) * rows)));
    sum_t[row] += d.temperature_c[k];
    sum_w[row] += d.gyro_rad_s[k];
    ++n[row];
  }
  std::vector<NvmThermalRow> table;
  for (size_t row = 0; row < static_cast<size_t>(rows); ++row) {
    if (n[row] < 20) continue;  // a row needs 0.1 s of scans at least
    NvmThermalRow r;
    r.temperature_c = static_cast<float>(sum_t[row] / static_cast<double>(n[row]));
    if (!table.empty() && !(r.temperature_c > table.back().temperature_c)) continue;
    for (size_t a = 0; a < 3; ++a) r.gyro_offset_v[a] = static_cast<float>(sum_w[row][a] / static_cast<double>(n[row]) * sensitivity[a]);
    table.push_back(r);
  }
  return table;
}

std::string characteristics_table(const CalibrationResult& r) {
  std::ostringstream out;
  out << std::setprecision(3);
  const auto& a = r.accelerometer_characteristics;
  const auto& g = r.gyroscope_characteristics;
  auto row = [&](const char* name, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyro, const char* paper) {
    out << std::left << std::setw(24) << name << std::right;
    for (int i = 0; i < 3; ++i) out << std::setw(10) << acc[i];
    for (int i = 0; i < 3; ++i) out << std::setw(10) << gyro[i];
    out << "   " << paper << "\n";
  };
  out << std::left << std::setw(24) << "(III.A)" << std::right << std::setw(10) << "acc_x" << std::setw(10) << "acc_y"
      << std::setw(10) << "acc_z" << std::setw(10) << "gyro_x" << std::setw(10) << "gyro_y" << std::setw(10) << "gyro_z"
      << "   paper\n";
  row("accuracy % fs", a.accuracy_pct_fs, g.accuracy_pct_fs, "0.3");
  row("nonlinearity % fs", a.nonlinearity_pct_fs, g.nonlinearity_pct_fs, "< 0.1");
  row("hysteresis % fs", a.hysteresis_pct_fs, g.hysteresis_pct_fs, "< 0.1");
  row("crosstalk raw %", a.crosstalk_raw_pct_fs, g.crosstalk_raw_pct_fs, "absent");
  row("crosstalk calibrated %", a.crosstalk_pct_fs, g.crosstalk_pct_fs, "absent");
  row("resolution (g, deg/s)", a.resolution / 9.80665, g.resolution * 180.0 / 3.14159265358979323846, "2e-4 g, 0.04 deg/s");
  return out.str();
}

// The three scenarios of one unit, loaded and checked before anything runs: the kinds of motion, and that
// they describe one unit.
struct Unit {
  LoadedRun faces, rates;
  std::optional<LoadedRun> oven;
  hil::rig::PlacedCalibrationSchedule faces_schedule, rates_schedule;
};

Unit load_unit(const CalibrateOptions& o) {
  LoadedRun faces{load_scenario(o.faces_scenario, o.profiles_dir, o.seed), {}};
  LoadedRun rates{load_scenario(o.rates_scenario, o.profiles_dir, o.seed), {}};
  std::optional<LoadedRun> oven;
  if (!o.oven_scenario.empty()) oven.emplace(LoadedRun{load_scenario(o.oven_scenario, o.profiles_dir, o.seed), {}});
  auto faces_schedule = schedule_of(faces, o.faces_scenario, "faces");
  auto rates_schedule = schedule_of(rates, o.rates_scenario, "rates");
  auto same_unit = [](const LoadedRun& a, const LoadedRun& b) {
    return a.scenario.profile.SerializeAsString() == b.scenario.profile.SerializeAsString() && a.scenario.seed == b.scenario.seed;
  };
  if (!same_unit(faces, rates) || (oven && !same_unit(faces, *oven))) {
    throw UsageError("the calibration scenarios describe different units (profile, board layout or seed)");
  }
  return {std::move(faces), std::move(rates), std::move(oven), std::move(faces_schedule), std::move(rates_schedule)};
}

// The chains' LSBs and full scales, for the III.A characteristics.
CharacteristicsOptions characteristics_options(const hil::v1::DeviceProfile& profile) {
  CharacteristicsOptions characteristics;
  for (const auto& c : profile.channels()) {
    const int axis = static_cast<int>(c.axis()) - 1;
    if (axis < 0 || axis > 2) continue;
    const double lsb = hil::device::NominalConversion(c, profile).lsb_unit();
    if (c.kind() == hil::v1::CHANNEL_KIND_ACCELEROMETER) {
      characteristics.accelerometer_lsb_m_s2[axis] = lsb;
      characteristics.accelerometer_full_scale_m_s2 = c.range_max_unit();
    } else if (c.kind() == hil::v1::CHANNEL_KIND_GYROSCOPE) {
      characteristics.gyroscope_lsb_rad_s[axis] = lsb;
      characteristics.gyroscope_full_scale_rad_s = c.range_max_unit();
    }
  }
  return characteristics;
}

// The firmware's matrix and offset (nominal code conversion) with the triad's calibration composed onto them.
void compose(std::array<std::array<float, 3>, 3>& m, std::array<float, 3>& b, const hil::reconstruction::TriadCalibration& c,
             double unit_scale) {
  Eigen::Matrix3d m_nom = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b_nom;
  for (int i = 0; i < 3; ++i) {
    b_nom[i] = b[static_cast<size_t>(i)];
    for (int j = 0; j < 3; ++j) m_nom(i, j) = m[static_cast<size_t>(i)][static_cast<size_t>(j)];
  }
  const Eigen::Matrix3d m_cal = c.matrix * m_nom;
  const Eigen::Vector3d b_cal = c.matrix * b_nom + unit_scale * c.offset;
  for (int i = 0; i < 3; ++i) {
    b[static_cast<size_t>(i)] = static_cast<float>(b_cal[i]);
    for (int j = 0; j < 3; ++j) m[static_cast<size_t>(i)][static_cast<size_t>(j)] = static_cast<float>(m_cal(i, j));
  }
}

// The firmware's NVM image: the calibration composed with the nominal code conversion, and the thermal
// table the faces and rates ran with: the oven's, or without an oven run the one their scenarios chose
// (the profile's nominal drift law with firmware.thermal_zeroing, zero offsets without). Any other table
// would move the offsets the fit has just measured.
NvmContents calibrated_nvm(const hil::v1::DeviceProfile& profile, const CalibrationResult& result,
                           const std::optional<std::vector<NvmThermalRow>>& oven_table, bool scenario_zeroing) {
  NvmContents nvm = nvm_contents_from_profile(profile, !scenario_zeroing);
  if (oven_table) nvm.thermal = *oven_table;
  compose(nvm.accelerometer_matrix, nvm.accelerometer_offset, result.accelerometer.calibration, 1.0);
  compose(nvm.gyroscope_matrix, nvm.gyroscope_offset, result.gyroscope.calibration, 180.0 / 3.14159265358979323846);
  return nvm;
}

// calibration.json, nvm.bin, summary.json and calibration.txt into `dir`; fills out.summary and out.table.
void write_calibration_files(const std::filesystem::path& dir, const hil::v1::DeviceProfile& profile, uint64_t seed,
                             const NvmContents& nvm, const std::string& thermal_source, CalibrateOutcome& out) {
  const auto image = serialise_nvm(nvm);
  write_file(dir / "nvm.bin", std::string(image.begin(), image.end()));
  nlohmann::json calibration = calibration_json(out.result);
  nlohmann::json thermal = nlohmann::json::array();
  for (const auto& row : nvm.thermal) {
    thermal.push_back({{"temperature_c", row.temperature_c},
                       {"gyro_offset_v", {row.gyro_offset_v[0], row.gyro_offset_v[1], row.gyro_offset_v[2]}}});
  }
  calibration["thermal_table"] = {{"source", thermal_source}, {"rows", thermal}};
  calibration["unit"] = {{"device_profile", profile.name()}, {"seed", seed}};
  // The unit and the thermal table beside the matrices (the folder is renamed into place whole, so the
  // files need no rename of their own).
  write_file(dir / "calibration.json", calibration.dump(2) + "\n");
  out.table = "unit: profile " + profile.name() + ", seed " + std::to_string(seed) + "\n" + characteristics_table(out.result);
  out.summary = {{"unit", calibration["unit"]},
                 {"accelerometer_points", out.result.accelerometer_points.size()},
                 {"gyroscope_points", out.result.gyroscope_points.size()},
                 {"thermal_rows", nvm.thermal.size()},
                 {"thermal_source", thermal_source},
                 {"characteristics", {{"accelerometer", calibration["accelerometer"]["characteristics"]},
                                      {"gyroscope", calibration["gyroscope"]["characteristics"]}}},
                 {"files", {"calibration.json", "nvm.bin", "calibration.txt", "faces/", "rates/"}}};
  write_file(dir / "summary.json", out.summary.dump(2) + "\n");
  write_file(dir / "calibration.txt", out.table);
}

// 1. The oven (zeroing off): the thermal table, indexed by the unit's own LM335 reading. 2. The faces
// and the rates with that table in the firmware's NVM, so that C_A and C_RG (with their offsets) are
// fitted on the zeroed outputs the unit will send from now on (paper II.A then II.D).
CalibrateOutcome calibrate_into(const CalibrateOptions& o, const std::filesystem::path& dir) {
  Unit unit = load_unit(o);
  std::optional<std::filesystem::path> thermal_image;
  std::optional<std::vector<NvmThermalRow>> table;
  std::string thermal_source = unit.faces.scenario.firmware.thermal_zeroing ? "the profile's nominal drift law (no oven run)"
                                                                             : "zero offsets (no oven run, zeroing off)";
  if (unit.oven) {
    unit.oven = run_one(std::move(*unit.oven), o.oven_scenario, dir / "oven");
    table = thermal_table(unit.oven->run.decoded, unit.oven->scenario.profile, o.thermal_rows);
    NvmContents zeroing = nvm_contents_from_profile(unit.oven->scenario.profile, false);
    zeroing.thermal = *table;
    thermal_image = dir / "thermal_nvm.bin";
    const auto image = serialise_nvm(zeroing);
    write_file(*thermal_image, std::string(image.begin(), image.end()));
    thermal_source = o.oven_scenario.filename().string();
  }
  const LoadedRun faces = run_one(std::move(unit.faces), o.faces_scenario, dir / "faces", thermal_image);
  const LoadedRun rates = run_one(std::move(unit.rates), o.rates_scenario, dir / "rates", thermal_image);
  const hil::v1::DeviceProfile& profile = faces.scenario.profile;
  AveragingOptions averaging;
  averaging.lag_s = faces.run.summary.at("filter_lag_s").get<double>();  // the receiver's own figure
  averaging.gravity_m_s2 = faces.scenario.rig.gravity_m_s2();
  // From the nominal chain; a trial's part tolerances move fc, and the settling, by a few per cent.
  averaging.settle_s = settle_time_s(profile.filter_cutoff_hz(), profile.filter_q());
  auto acc = accelerometer_points(faces.run.decoded, shifted(unit.faces_schedule), averaging);
  auto gyro = gyroscope_points(rates.run.decoded, shifted(unit.rates_schedule), averaging);
  CalibrateOutcome out;
  out.result = calibrate(std::move(acc), std::move(gyro), characteristics_options(profile));
  write_calibration_files(dir, profile, faces.scenario.seed, calibrated_nvm(profile, out.result, table, faces.scenario.firmware.thermal_zeroing), thermal_source, out);
  return out;
}

}  // namespace

CalibrateOutcome run_calibration(const CalibrateOptions& o) {
  OutputFolder folder(o.out_dir, o.force);
  CalibrateOutcome out = calibrate_into(o, folder.partial_dir());
  folder.commit();
  return out;
}

}  // namespace hil::harness
