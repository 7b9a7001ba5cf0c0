// `hil calibrate` through the whole loop on the paper unit (profile paper, seed 1, the 4 x 5 cm board):
// the oven's table, C_A from the six faces and C_RG from the constant rates, then fresh runs with them.
#include <cmath>
#include <fstream>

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
  // "Near 0.3 deg": within a factor of three either way (one unit, one seed; the campaign gives the spread).
  EXPECT_GT(at_10s, 0.1);
  EXPECT_LT(at_10s, 0.9);
  // The growth is dominated by the linear term, as in eq. 7.
  EXPECT_GT(coef[1], 0);
  std::printf("static, zeroed and calibrated: %.3f deg after 10 s (paper 0.3); fit %.3g + %.3g t + %.3g t^2 deg "
              "(eq. 7: 0.02 + 0.03 t + 0.0001 t^2)\n",
              at_10s, coef[0], coef[1], coef[2]);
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
