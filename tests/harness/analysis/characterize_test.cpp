// The bench characterisation of the chains (hil characterize): Bode tolerances on the ideal profile, the
// Allan deviation and the 12-bit quantisation floor on the paper profile, and the paper profile's
// resolution against the paper's III.A figures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "hil/analysis/characterize.hpp"
#include "hil/run/scenario.hpp"

namespace {

using nlohmann::json;

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";
const std::vector<std::string> kInertial = {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"};

// One characterisation per profile for the whole suite (each about 45 virtual s of sweep, plus the static
// record: about a second of processor time here).
class Characterize : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    hil::harness::CharacterizeOptions ideal_options;
    ideal_options.allan_duration_s = 20;
    ideal_ = new json(hil::harness::characterize(hil::harness::load_profile(kProfiles / "ideal.yaml"), ideal_options));

    hil::harness::CharacterizeOptions paper_options;  // the defaults: the 600 s static record
    // The paper's sensors and chains with an ideal converter: the white-noise level and the 12-bit floor
    // are properties of the noise and of a perfect 12-bit quantiser; the converter's own DNL and INL add
    // an error of their own (docs/characterization.md).
    auto paper = hil::harness::load_profile(kProfiles / "paper.yaml");
    paper.set_adc_offset_range_lsb(0);
    paper.set_adc_gain_error_range(0);
    paper.set_adc_reference_error_range(0);
    paper.set_adc_inl_bow_range_lsb(0);
    paper.set_adc_dnl_rms_lsb(0);
    paper.set_adc_aperture_delay_ns(0);
    paper.set_adc_aperture_jitter_rms_ns(0);
    paper_ = new json(hil::harness::characterize(paper, paper_options));
  }
  static void TearDownTestSuite() {
    delete ideal_;
    delete paper_;
  }
  static json* ideal_;
  static json* paper_;
};
json* Characterize::ideal_ = nullptr;
json* Characterize::paper_ = nullptr;

TEST_F(Characterize, IdealBodeMeetsTheIssueTolerances) {
  const json& r = *ideal_;
  ASSERT_EQ(r["channels"].size(), 7u);
  for (const auto& name : r["channels"]) {
    const auto& b = r["bode"][name.get<std::string>()];
    SCOPED_TRACE(name.get<std::string>());
    EXPECT_NEAR(b["f_3db_hz"].get<double>(), 14.0, 0.01 * 14.0);                     // -3 dB at 14 Hz ± 1 %
    EXPECT_NEAR(b["passband_gain_electrical"].get<double>(), 10.0, 0.001 * 10.0);    // 20 dB ± 0.1 %
    EXPECT_NEAR(b["passband_gain_electrical_db"].get<double>(), 20.0, 20 * std::log10(1.001));
    EXPECT_NEAR(b["passband_gain_physical"].get<double>(), 1.0, 1e-3);               // 1 × H in physical units
    EXPECT_NEAR(b["phase_at_fc_deg"].get<double>(), -90.0, 1.0);                     // -90° ± 1° at the cut-off
    EXPECT_LE(b["max_abs_magnitude_error_db"].get<double>(), 0.05);                  // analytic within 0.05 dB
    double f_max = 0;
    for (const auto& p : b["points"]) f_max = std::max(f_max, p["frequency_hz"].get<double>());
    EXPECT_GE(f_max, 100.0 - 1e-9);  // ... measured up to 100 Hz
  }
  for (const auto& c : r["checks"]) {
    if (c["name"].get<std::string>().rfind("bode_", 0) == 0) {
      EXPECT_TRUE(c["pass"].get<bool>()) << c.dump();
    }
  }
}

TEST_F(Characterize, PaperChainsAreSecondOrderLowPassesOfTheirOwnParts) {
  // The paper profile draws each chain's parts per trial, so its fc and Q are not the nominal ones; the
  // response identified from the measurement (f0 where the phase is −90°, Q = |H(f0)|) fits the whole sweep.
  for (const auto& name : (*paper_)["channels"]) {
    const auto& b = (*paper_)["bode"][name.get<std::string>()];
    SCOPED_TRACE(name.get<std::string>());
    EXPECT_LE(b["max_abs_magnitude_error_vs_identified_db"].get<double>(), 0.05);
    EXPECT_NEAR(b["identified_f0_hz"].get<double>(), 14.0, 0.1 * 14.0);
    EXPECT_NEAR(b["identified_q"].get<double>(), std::sqrt(0.5), 0.1 * std::sqrt(0.5));
  }
}

TEST_F(Characterize, IdealStaticTransferIsLinearWithinHalfAnLsb) {
  for (const auto& name : (*ideal_)["channels"]) {
    const auto& s = (*ideal_)["static"][name.get<std::string>()];
    SCOPED_TRACE(name.get<std::string>());
    EXPECT_NEAR(s["slope"].get<double>(), 1.0, 5e-4);
    EXPECT_LE(s["linearity_max_deviation_pct_fs"].get<double>(), 0.1);  // the paper's < ±0.1 % fs
    EXPECT_LE(s["max_abs_error_vs_input_lsb"].get<double>(), 0.5 + 1e-6);  // a rounding quantiser, noise-free
  }
}

TEST_F(Characterize, IdealStaticRecordHasNoNoiseAndNoAllanDeviation) {
  // Without noise a constant input gives one constant code: the std dev and the Allan deviation are 0 at
  // every τ. The 12-bit floor is then a bias within ±LSB/2, invisible in a static record (no dither).
  for (const auto& name : (*ideal_)["channels"]) {
    const auto& n = (*ideal_)["noise"][name.get<std::string>()];
    EXPECT_EQ(n["noise_rms"].get<double>(), 0.0) << name;
    EXPECT_FALSE(n["dithered"].get<bool>());
    for (const auto& p : (*ideal_)["allan"][name.get<std::string>()]["points"]) EXPECT_EQ(p["adev"].get<double>(), 0.0);
  }
}

TEST_F(Characterize, PaperAllanDeviationRecoversTheWhiteNoiseLevel) {
  for (const auto& name : kInertial) {
    const auto& a = (*paper_)["allan"][name];
    SCOPED_TRACE(name);
    EXPECT_NEAR(a["white_noise_ratio"].get<double>(), 1.0, 0.10);  // within 10 % of e_r / sqrt(2 τ ENBW)
    EXPECT_NEAR(a["expected_ratio"].get<double>(), 1.0, 0.10);     // and of the filter + quantisation model
    EXPECT_NEAR(a["recovered_e_r"].get<double>(), a["configured_e_r"].get<double>(), 0.10 * a["configured_e_r"].get<double>());
  }
  // e_r of the paper: 0.1 deg/s, 1e-2 m/s².
  EXPECT_NEAR((*paper_)["allan"]["gyro_x"]["configured_e_r"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR((*paper_)["allan"]["acc_x"]["configured_e_r"].get<double>(), 1e-2, 1e-12);
}

TEST_F(Characterize, PaperStaticRecordShowsTheTwelveBitQuantisationFloor) {
  for (const auto& name : kInertial) {
    const auto& n = (*paper_)["noise"][name];
    const auto& a = (*paper_)["allan"][name];
    SCOPED_TRACE(name);
    // e_r is 0.55 LSB (gyros) and 0.82 LSB (accelerometers): enough to dither the quantiser, so the error
    // of each code is uniform over one LSB of a 12-bit converter, RMS LSB/√12, and the record's RMS is
    // sqrt(e_r² + LSB²/12). The error is nearly white: its Allan deviation at one sample is
    // LSB/√12 · sqrt(1 − ρ), with ρ the correlation of successive errors, which the filtered noise (16 ms
    // time constant, samples 5 ms apart) leaves at about 0.25 for the gyros and below 0.1 for the accelerometers.
    ASSERT_TRUE(n["dithered"].get<bool>());
    const double lsb = n["lsb"].get<double>();
    EXPECT_NEAR(n["quantization_error_rms"].get<double>() / (lsb / std::sqrt(12.0)), 1.0, 0.10);
    EXPECT_GT(a["quantization_error_adev_tau0_over_lsb_sqrt12"].get<double>(), 0.8);
    EXPECT_LT(a["quantization_error_adev_tau0_over_lsb_sqrt12"].get<double>(), 1.05);
    EXPECT_NEAR(n["noise_rms"].get<double>(), n["noise_rms_expected"].get<double>(), 0.10 * n["noise_rms_expected"].get<double>());
    EXPECT_GT(n["noise_rms"].get<double>(), n["noise_rms_configured_e_r"].get<double>());  // the floor adds to e_r
  }
  // The LM335 has no noise in the profile: a constant code, no information below one LSB.
  EXPECT_EQ((*paper_)["noise"]["temp"]["noise_rms"].get<double>(), 0.0);
}

TEST_F(Characterize, PaperResolutionIsComputedAndDoesNotMeetThePaperFigures) {
  const auto& gyro = (*paper_)["noise"]["gyro_x"];
  const auto& acc = (*paper_)["noise"]["acc_x"];
  // One code of the 12-bit ADC: 5 V / 4096 / (G · S): 0.1822 deg/s (S = 0.67 mV/(deg/s)), 1.221e-3 g (100 mV/g).
  EXPECT_NEAR(gyro["lsb"].get<double>(), 5.0 / 4096 / (10 * 0.67e-3), 1e-9);
  EXPECT_NEAR(acc["lsb_g"].get<double>(), 5.0 / 4096 / (10 * 0.1), 1e-9);
  // Resolution = max(1 LSB, RMS noise): the LSB dominates (the noise is below one code).
  EXPECT_DOUBLE_EQ(gyro["resolution"].get<double>(), gyro["lsb"].get<double>());
  EXPECT_DOUBLE_EQ(acc["resolution_g"].get<double>(), acc["lsb_g"].get<double>());
  // The paper's III.A: better than 0.04 deg/s and 2e-4 g. A plain 12-bit code over these ranges does not
  // resolve that in one sample, and the result says so.
  EXPECT_DOUBLE_EQ(gyro["paper_resolution"].get<double>(), 0.04);
  EXPECT_NEAR(acc["paper_resolution"].get<double>(), 2e-4 * 9.80665, 1e-12);
  EXPECT_GT(gyro["resolution"].get<double>(), 4 * 0.04);
  EXPECT_GT(acc["resolution_g"].get<double>(), 6 * 2e-4);
  EXPECT_FALSE(gyro["meets_paper_resolution"].get<bool>());
  EXPECT_FALSE(acc["meets_paper_resolution"].get<bool>());
  // Averaging does reach them, dithered by the sensor noise: the white line predicts e_r²/(2 ENBW r²),
  // 0.20 s for the gyros and 0.84 s for the accelerometers; the measured curve crosses near there.
  const double gyro_tau = gyro["averaging_time_to_paper_resolution_s"].get<double>();
  const double gyro_tau_white = gyro["averaging_time_to_paper_resolution_white_line_s"].get<double>();
  EXPECT_NEAR(gyro_tau_white, 0.1 * 0.1 / (2 * 15.5508 * 0.04 * 0.04), 1e-3);
  EXPECT_NEAR(gyro_tau, gyro_tau_white, 0.3 * gyro_tau_white);
  const double acc_tau = acc["averaging_time_to_paper_resolution_s"].get<double>();
  const double acc_tau_white = acc["averaging_time_to_paper_resolution_white_line_s"].get<double>();
  EXPECT_NEAR(acc_tau, acc_tau_white, 0.3 * acc_tau_white);
}

TEST_F(Characterize, ChecksAreListedWithTolerances) {
  for (const json* r : {ideal_, paper_}) {
    ASSERT_TRUE((*r)["checks"].is_array());
    EXPECT_FALSE((*r)["checks"].empty());
    for (const auto& c : (*r)["checks"]) {
      EXPECT_TRUE(c.contains("tolerance") && c.contains("expected") && c.contains("pass")) << c.dump();
    }
  }
}

TEST(CharacterizeFiles, WritesCsvPngAndJson) {
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) GTEST_SKIP() << "rsvg-convert (librsvg2-bin) missing";
  const auto dir = std::filesystem::temp_directory_path() / ("characterize_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  hil::harness::CharacterizeOptions options;
  options.channels = {"gyro_z", "temp"};
  options.sweep_frequencies_hz = {1, 14, 40};
  options.static_points = 4;
  options.allan_duration_s = 10;
  options.out_dir = dir;
  const json r = hil::harness::characterize(hil::harness::load_profile(kProfiles / "paper.yaml"), options);
  for (const char* f : {"bode.csv", "bode.png", "static.csv", "static.png", "noise.csv", "allan.csv", "allan.png", "characterization.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  std::ifstream png(dir / "bode.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::ifstream in(dir / "characterization.json");
  const json back = json::parse(in);
  EXPECT_EQ(back["channels"], json({"gyro_z", "temp"}));
  std::ifstream bode(dir / "bode.csv");
  std::string header;
  std::getline(bode, header);
  EXPECT_EQ(header.rfind("channel,unit,frequency_hz", 0), 0u);
  std::filesystem::remove_all(dir);
}

TEST(CharacterizeOptions, RejectsBadInput) {
  const auto profile = hil::harness::load_profile(kProfiles / "ideal.yaml");
  hil::harness::CharacterizeOptions options;
  options.channels = {"gyro_w"};
  EXPECT_THROW(hil::harness::characterize(profile, options), std::invalid_argument);
  options.channels = {};
  options.sweep_frequencies_hz = {-1};
  EXPECT_THROW(hil::harness::characterize(profile, options), std::invalid_argument);
  options.sweep_frequencies_hz = {};
  options.allan_duration_s = 1;
  EXPECT_THROW(hil::harness::characterize(profile, options), std::invalid_argument);
}

TEST(AllanDeviation, WhiteNoiseFallsAsOneOverSqrtM) {
  std::mt19937_64 gen(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(200000);
  for (auto& v : x) v = normal(gen);
  const auto adev = hil::harness::overlapping_allan_deviation(x, {1, 4, 16, 64});
  for (size_t k = 0; k < adev.size(); ++k) EXPECT_NEAR(adev[k] * std::sqrt(double(1 << (2 * k))), 1.0, 0.05) << k;
}

}  // namespace
