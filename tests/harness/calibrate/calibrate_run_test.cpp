// `hil calibrate` through the whole loop on the paper unit (profile paper, seed 1, the 4 x 5 cm board):
// the oven's table, C_A from the six faces and C_RG from the constant rates, then fresh runs with them.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Dense>

#include <gtest/gtest.h>

#include "../run_helpers.hpp"

namespace hil::test {
namespace {

const std::filesystem::path& calibration() {
  static const std::filesystem::path dir = [] {
    const auto d = scratch("calibrate");
    const auto r = hil_command("calibrate --out " + d.string(), d);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  return dir;
}

using Matrix = std::array<std::array<double, 3>, 3>;

// The unit's own transfer from what the faces run drew (summary.json): per channel (1 + γ)·(sensitive
// axis), times the amplifier's gain error, divided by the ADC's (it scales the thresholds, so the codes
// by its inverse). The calibration must be its inverse.
Matrix unit_transfer(const nlohmann::json& s, const std::array<const char*, 3>& names) {
  Matrix m{};
  const double adc_gain = s["adc_errors"]["gain_error"].get<double>();
  for (int i = 0; i < 3; ++i) {
    double gamma = 0, amp = 0;
    std::vector<double> axis;
    for (const auto& e : s["sensor_errors"]) {
      if (e["name"] == names[i]) {
        gamma = e["sensitivity_error"].get<double>();
        axis = e["sensitive_axis"].get<std::vector<double>>();
      }
    }
    for (const auto& e : s["chain_errors"]) {
      if (e["name"] == names[i]) amp = e["amplifier_gain_error"].get<double>();
    }
    EXPECT_EQ(axis.size(), 3u) << names[i];
    for (int j = 0; j < 3 && axis.size() == 3; ++j) m[i][j] = (1 + gamma) * (1 + amp) / (1 + adc_gain) * axis[j];
  }
  return m;
}

TEST(Calibrate, RecoversTheUnitsMisalignmentsAndScaleErrors) {
  const auto& dir = calibration();
  const auto cal = nlohmann::json::parse(read_file(dir / "calibration.json"));
  const auto faces = summary(dir / "faces");
  // A tenth of the paper's accuracy figure (0.3 % fs, III.A): every entry of C·M − I below 3e-4.
  constexpr double kBound = 0.1 * 0.3e-2;
  for (const auto& [triad, names] : {std::pair{"accelerometer", std::array<const char*, 3>{"acc_x", "acc_y", "acc_z"}},
                                     std::pair{"gyroscope", std::array<const char*, 3>{"gyro_x", "gyro_y", "gyro_z"}}}) {
    const Matrix m = unit_transfer(faces, names);
    double worst = 0, injected = 0;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        double cm = 0;
        for (int k = 0; k < 3; ++k) cm += cal[triad]["matrix"][i][k].get<double>() * m[k][j];
        worst = std::max(worst, std::abs(cm - (i == j ? 1.0 : 0.0)));
        injected = std::max(injected, std::abs(m[i][j] - (i == j ? 1.0 : 0.0)));
      }
    }
    EXPECT_LT(worst, kBound) << triad;
    EXPECT_GT(injected, worst) << triad << ": the calibration must undo more than it leaves";
    std::printf("%s: injected max |M - I| = %.2e, calibrated max |C M - I| = %.2e (bound %.1e)\n", triad, injected, worst, kBound);
  }
  // The III.A characteristics within the paper's figures.
  for (const char* triad : {"accelerometer", "gyroscope"}) {
    const auto& c = cal[triad]["characteristics"];
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(c["accuracy_pct_fs"][a].get<double>(), 0.3) << triad;
      EXPECT_LT(c["nonlinearity_pct_fs"][a].get<double>(), 0.1) << triad;
    }
  }
  EXPECT_EQ(std::filesystem::file_size(dir / "nvm.bin"), 368u);
  const auto& rows = cal["thermal_table"]["rows"];
  ASSERT_GE(rows.size(), 8u);
  for (size_t i = 1; i < rows.size(); ++i) EXPECT_GT(rows[i]["temperature_c"].get<double>(), rows[i - 1]["temperature_c"].get<double>());
}

// A fresh run of the same unit (same profile, layout and seed) with the firmware's new NVM image and the
// PC's calibration file, against the same run on nominal values.
std::filesystem::path fresh_scenario(const std::string& name, const std::string& motion, double duration_s, bool calibrated) {
  const auto dir = scratch("calibrate-fresh");
  std::filesystem::create_directories(dir);
  const auto file = dir / (name + ".yaml");
  std::ofstream f(file);
  f << "name: " << name << "\nduration_s: " << duration_s << "\nseed: 1\nmotion: " << motion
    << "\nenvironment: {temperature_c: 25}\ndevice: {profile: paper, board_layout: board_4x5cm}\n";
  if (calibrated) {
    f << "firmware: {nvm: " << (calibration() / "nvm.bin").string() << "}\nreconstruction: {calibration: "
      << (calibration() / "calibration.json").string() << "}\n";
  }
  return file;
}

nlohmann::json pose_of(const std::filesystem::path& scenario) {
  const auto out = scratch("calibrate-out-" + scenario.stem().string());
  const auto r = hil("\"" + scenario.string() + "\" --transport inproc --out " + out.string(), out);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return summary(out)["pose"];
}

TEST(Calibrate, ShrinksTheErrorsOfAFreshRun) {
  const std::string rotation = "{kind: rotation, axis: z, shape: one_minus_cos, amplitude_deg: 60, frequency_hz: 1}";
  const auto raw = pose_of(fresh_scenario("rotation_raw", rotation, 4, false));
  const auto cal = pose_of(fresh_scenario("rotation_calibrated", rotation, 4, true));
  EXPECT_EQ(cal["calibration"], "calibration.json");
  const double raw_angle = raw["angle_error"]["max_deg"], cal_angle = cal["angle_error"]["max_deg"];
  const double raw_d = raw["displacement_error"]["max_m"], cal_d = cal["displacement_error"]["max_m"];
  EXPECT_LT(cal_angle, 0.5 * raw_angle);
  EXPECT_LT(cal_d, raw_d);
  std::printf("rotation 60 deg 1 Hz, 4 s: max angle error %.3f -> %.3f deg, max displacement error %.3f -> %.3f m\n",
              raw_angle, cal_angle, raw_d, cal_d);
}

// Section III.B: after thermal zeroing the static orientation error after 10 s is about 0.3 deg, and it
// grows as eq. 7, 0.02 + 0.03·t + 0.0001·t² deg. The fitted coefficients are reported beside the paper's.
TEST(Calibrate, StaticOrientationErrorAfterZeroingIsNearThePapers) {
  const auto pose = pose_of(fresh_scenario("static_calibrated", "{kind: static}", 30, true));
  const auto& t = pose["series"]["t_s"];
  const auto& e = pose["series"]["angle_error_deg"];
  double at_10s = -1;
  // Least squares a + b·t + c·t² over the series.
  double s[5] = {0, 0, 0, 0, 0}, r[3] = {0, 0, 0};
  for (size_t i = 0; i < t.size(); ++i) {
    const double ti = t[i].get<double>(), yi = e[i].get<double>();
    if (std::abs(ti - 10.0) < 1e-9) at_10s = yi;
    if (ti <= 0) continue;
    double p = 1;
    for (int k = 0; k < 5; ++k, p *= ti) s[k] += p;
    r[0] += yi;
    r[1] += yi * ti;
    r[2] += yi * ti * ti;
  }
  // Solve the 3x3 normal equations by Cramer's rule (well conditioned over 0.25 .. 30 s).
  const double m[3][3] = {{s[0], s[1], s[2]}, {s[1], s[2], s[3]}, {s[2], s[3], s[4]}};
  auto det = [](const double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  double coef[3];
  for (int k = 0; k < 3; ++k) {
    double mk[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) mk[i][j] = j == k ? r[i] : m[i][j];
    }
    coef[k] = det(mk) / det(m);
  }
  // Not worse than the paper's 0.3 deg after 10 s (one unit, one seed; the campaign gives the spread), and
  // no jump at the start: the firmware zeroes from its first scan, so the constant term is below eq. 7's.
  EXPECT_GT(at_10s, 0.0);
  EXPECT_LT(at_10s, 0.3);
  EXPECT_LT(std::abs(coef[0]), 0.02);
  // The growth is dominated by the linear term, as in eq. 7.
  EXPECT_GT(coef[1], 0);
  EXPECT_GT(coef[1] * 10, std::abs(coef[2]) * 100);
  std::printf("static, zeroed and calibrated: %.3f deg after 10 s (paper 0.3); fit %.3g + %.3g t + %.3g t^2 deg "
              "(eq. 7: 0.02 + 0.03 t + 0.0001 t^2)\n",
              at_10s, coef[0], coef[1], coef[2]);
}

// The ideal unit (every error source off) reads its still channels half an LSB high: the converter's
// zero-input voltage sits on a code threshold and the code's centre is decoded. That is deterministic, so
// calibration must remove it: every channel's calibrated reading at zero input, in a fresh run of the
// faces (all six channels see a zero input on some face), within 0.02 LSB; and a fresh rotation's angle
// and displacement errors must both fall.
std::filesystem::path ideal_scenario(const std::filesystem::path& dir, const std::string& name, const std::string& body,
                                     const std::filesystem::path& calibration_dir = {}) {
  const auto file = dir / (name + ".yaml");
  std::ofstream f(file);
  f << "name: " << name << "\nseed: 1\n" << body << "device: {profile: ideal}\n";
  if (!calibration_dir.empty()) {
    f << "firmware: {nvm: " << (calibration_dir / "nvm.bin").string() << "}\nreconstruction: {calibration: "
      << (calibration_dir / "calibration.json").string() << "}\n";
  }
  return file;
}

const std::string kIdealFaces = "duration_s: 46\nmotion: {kind: calibration_faces, dwell_s: 6, turn_s: 2}\n";

// Columns of samples.csv by name, as numbers.
std::map<std::string, std::vector<double>> samples_of(const std::filesystem::path& run) {
  std::istringstream in(read_file(run / "samples.csv"));
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::istringstream header(line); std::getline(header, cell, ',');) names.push_back(cell);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (size_t i = 0; i < names.size() && std::getline(row, cell, ','); ++i) columns[names[i]].push_back(std::stod(cell));
  }
  return columns;
}

TEST(Calibrate, RemovesTheIdealUnitsHalfLsbAtRest) {
  const auto dir = scratch("calibrate-ideal");
  std::filesystem::create_directories(dir);
  const auto faces = ideal_scenario(dir, "faces", kIdealFaces);
  const auto rates = ideal_scenario(dir, "rates",
                                    "duration_s: 664\nmotion: {kind: calibration_rates, rates_deg_s: [10, 20, 30, 40, 50, 60], "
                                    "plateau_s: 6, ramp_s: 1, rest_s: 1, turn_s: 2}\n");
  const auto cal_dir = dir / "calibration";
  const auto r = hil_command("calibrate --no-oven --faces " + faces.string() + " --rates " + rates.string() + " --out " +
                                 cal_dir.string(), cal_dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto cal = nlohmann::json::parse(read_file(cal_dir / "calibration.json"));

  // A fresh faces run; the calibration applied to its decoded values as the reconstruction applies it.
  const auto fresh = dir / "fresh-faces";
  ASSERT_EQ(hil("\"" + ideal_scenario(dir, "fresh_faces", kIdealFaces).string() + "\" --transport inproc --out " + fresh.string(),
                fresh).exit_code, 0);
  const auto columns = samples_of(fresh);
  constexpr double kPi = 3.14159265358979323846;
  const double acc_lsb = 5.0 / 4096 / 10 / 0.1 * 9.80665, gyro_lsb = 5.0 / 4096 / 10 / 0.67e-3 * kPi / 180;
  struct Triad {
    const char* name;
    std::array<const char*, 3> columns;
    double to_si, lsb;
    const char* offset;
  };
  const double lag_s = summary(fresh)["filter_lag_s"].get<double>();
  // Face k (z_up, z_down, x_up, x_down, y_up, y_down: the schedule's order) dwells from 8k to 8k + 6 s.
  const std::array<std::array<int, 3>, 6> up = {{{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}}};
  for (const Triad& t : {Triad{"accelerometer", {"acc_x_m_s2", "acc_y_m_s2", "acc_z_m_s2"}, 1.0, acc_lsb, "offset_m_s2"},
                         Triad{"gyroscope", {"gyro_x_deg_s", "gyro_y_deg_s", "gyro_z_deg_s"}, kPi / 180, gyro_lsb, "offset_rad_s"}}) {
    for (int face = 0; face < 6; ++face) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      size_t n = 0;
      for (size_t k = 0; k < columns.at("t_s").size(); ++k) {
        const double motion_t = columns.at("t_s")[k] - lag_s;
        if (motion_t < 8 * face + 1 || motion_t > 8 * face + 5.5) continue;
        for (int i = 0; i < 3; ++i) sum[i] += columns.at(t.columns[static_cast<size_t>(i)])[k] * t.to_si;
        ++n;
      }
      ASSERT_GT(n, 100u);
      const Eigen::Vector3d raw = sum / static_cast<double>(n);
      for (int i = 0; i < 3; ++i) {
        const bool zero_input = std::string(t.name) == "gyroscope" || up[static_cast<size_t>(face)][static_cast<size_t>(i)] == 0;
        if (!zero_input) continue;
        double calibrated = cal[t.name][t.offset][i].get<double>();
        for (int j = 0; j < 3; ++j) calibrated += cal[t.name]["matrix"][i][j].get<double>() * raw[j];
        EXPECT_NEAR(raw[i] / t.lsb, 0.5, 1e-3) << t.name << " axis " << i << " face " << face << ": the bias calibrated";
        EXPECT_LT(std::abs(calibrated) / t.lsb, 0.02) << t.name << " axis " << i << " face " << face;
      }
    }
  }

  const std::string rotation =
      "duration_s: 4\nmotion: {kind: rotation, axis: z, shape: one_minus_cos, amplitude_deg: 60, frequency_hz: 1}\n";
  const auto raw = pose_of(ideal_scenario(dir, "ideal_rotation_raw", rotation));
  const auto calibrated = pose_of(ideal_scenario(dir, "ideal_rotation_calibrated", rotation, cal_dir));
  const double raw_angle = raw["angle_error"]["max_deg"], cal_angle = calibrated["angle_error"]["max_deg"];
  const double raw_d = raw["displacement_error"]["max_m"], cal_d = calibrated["displacement_error"]["max_m"];
  EXPECT_LT(cal_angle, raw_angle);
  EXPECT_LT(cal_d, raw_d);
  // Roll and pitch ride on the still x and y gyros: calibrated, they are exact.
  EXPECT_LT(calibrated["roll_error"]["max_deg"].get<double>(), 1e-6);
  EXPECT_LT(calibrated["pitch_error"]["max_deg"].get<double>(), 1e-6);
  std::printf("ideal unit, rotation 60 deg 1 Hz, 4 s: max angle error %.3f -> %.3f deg, max displacement error %.3f -> %.3f m\n",
              raw_angle, cal_angle, raw_d, cal_d);
}

TEST(Calibrate, AnExistingFolderIsRefusedAndABadScenarioNamed) {
  const auto& dir = calibration();
  EXPECT_EQ(hil_command("calibrate --no-oven --out " + dir.string(), dir.parent_path() / "again").exit_code, 2);
  const auto bad = scratch("calibrate-bad");
  const auto r = hil_command("calibrate --no-oven --faces scenarios/rotation_60deg_1hz.yaml --out " + bad.string(), bad);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("calibration_faces"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(bad));
}

}  // namespace
}  // namespace hil::test
