// Recorded motions: a 100 Hz recording of the library's own combined law (60° 1 Hz 1−cos about z on
// the 0.5 m carriage along x) gives back the law's rate, angular acceleration and specific force on the
// 10 kHz grid; bad files are refused with file, line and column; the stated noise gains hold.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "hil/rig/recorded_motion.hpp"
#include "hil/rig/truth_source.hpp"

namespace {

using namespace hil::rig;
constexpr double kPi = std::numbers::pi;

hil::v1::RigConfig combined_law() {
  hil::v1::RigConfig c;
  auto* law = c.mutable_law();
  law->set_kind(hil::v1::MOTION_KIND_COMBINED);
  law->set_axis(hil::v1::AXIS_Z);
  law->set_translation_axis(hil::v1::AXIS_X);
  law->set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  law->set_amplitude_rad(60.0 * kPi / 180.0);
  law->set_translation_amplitude_m(0.5);
  law->set_frequency_hz(1.0);
  law->set_periods(1);
  law->set_start_time_s(0.5);
  c.set_sample_period_ns(100'000);
  c.set_gravity_m_s2(9.80665);
  return c;
}

// The law sampled at 100 Hz over [0, 2.5] s: still before 0.5 s and after 1.5 s.
Recording record(const TruthSource& law) {
  Recording r;
  for (int k = 0; k <= 250; ++k) {
    const Kinematics s = law.at(std::int64_t{k} * 10'000'000);
    r.t_s.push_back(k * 0.01);
    r.position_m.push_back(s.position_m);
    r.orientation.push_back(s.orientation);
  }
  return r;
}

hil::v1::RigConfig recorded_config(const Recording& r, double smoothing_hz) {
  hil::v1::RigConfig c;
  set_recording(r, smoothing_hz, *c.mutable_law());
  c.set_sample_period_ns(100'000);
  c.set_gravity_m_s2(9.80665);
  return c;
}

struct Errors {
  double rate = 0, angular_acceleration = 0, specific_force = 0;
  void add(const Kinematics& a, const Kinematics& b) {
    rate = std::max(rate, (a.angular_velocity_rad_s - b.angular_velocity_rad_s).norm());
    angular_acceleration = std::max(angular_acceleration, (a.angular_acceleration_rad_s2 - b.angular_acceleration_rad_s2).norm());
    specific_force = std::max(specific_force, (a.specific_force_m_s2 - b.specific_force_m_s2).norm());
  }
};

TEST(RecordedMotion, ARecordingOfTheCombinedLawGivesBackItsKinematics) {
  const auto law = make_commanded_source(combined_law());
  const auto played = make_commanded_source(recorded_config(record(*law), kDefaultSmoothingHz));
  // The 1−cos law's acceleration jumps at its start (0.5 s) and stop (1.5 s); the smoother spreads each
  // jump over ~1/smoothing_hz, so those 0.1 s either side are measured apart.
  Errors inside, near_jumps;
  for (std::int64_t t_ns = 0; t_ns <= 2'500'000'000; t_ns += 100'000) {
    const double t = static_cast<double>(t_ns) * 1e-9;
    const bool near = std::abs(t - 0.5) < 0.1 || std::abs(t - 1.5) < 0.1;
    (near ? near_jumps : inside).add(played->at(t_ns), law->at(t_ns));
  }
  std::printf("away from the jumps: rate %.3g rad/s, angular acceleration %.3g rad/s², specific force %.3g m/s²\n",
              inside.rate, inside.angular_acceleration, inside.specific_force);
  std::printf("within 0.1 s of them: rate %.3g rad/s, angular acceleration %.3g rad/s², specific force %.3g m/s²\n",
              near_jumps.rate, near_jumps.angular_acceleration, near_jumps.specific_force);
  // The law's peaks: rate 3.3 rad/s, angular acceleration 20.7 rad/s², acceleration 9.9 m/s². Measured
  // away from the jumps: 1.0e-3 rad/s, 0.035 rad/s², 0.016 m/s²; near them 0.12 rad/s, 10.3 rad/s² and
  // 4.9 m/s² (half of each jump: a 100 Hz recording cannot tell a jump from a fast ramp).
  EXPECT_LT(inside.rate, 2e-3);
  EXPECT_LT(inside.angular_acceleration, 0.05);
  EXPECT_LT(inside.specific_force, 0.03);
  EXPECT_LT(near_jumps.rate, 0.15);
  EXPECT_LT(near_jumps.angular_acceleration, 12.0);
  EXPECT_LT(near_jumps.specific_force, 6.0);
}

TEST(RecordedMotion, StillBeforeTheStartAndAfterTheEnd) {
  const auto law = make_commanded_source(combined_law());
  auto c = recorded_config(record(*law), kDefaultSmoothingHz);
  c.mutable_law()->set_start_time_s(1.0);
  const auto played = make_commanded_source(c);
  for (const std::int64_t t_ns : {std::int64_t{0}, std::int64_t{900'000'000}, std::int64_t{4'000'000'000}}) {
    const Kinematics k = played->at(t_ns);
    EXPECT_EQ(k.angular_velocity_rad_s.norm(), 0.0);
    EXPECT_EQ(k.acceleration_m_s2.norm(), 0.0);
    EXPECT_NEAR(k.specific_force_m_s2.norm(), 9.80665, 1e-9);
  }
}

TEST(RecordedMotion, ARecordingThatDoesNotStartAtRestIsRefused) {
  Recording r;
  for (int k = 0; k < 50; ++k) {
    r.t_s.push_back(k * 0.01);
    r.position_m.emplace_back(0.2 * k * 0.01, 0, 0);  // 0.2 m/s from the first sample on
    r.orientation.push_back(Eigen::Quaterniond::Identity());
  }
  try {
    make_commanded_source(recorded_config(r, kDefaultSmoothingHz));
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not start at rest"), std::string::npos) << e.what();
  }
}

// The stated gains against white noise on a still recording: the RMS of the estimated acceleration
// (over the 10 kHz grid, away from the ends) is gain · σ within 10 %.
TEST(RecordedMotion, NoiseGainsMatchTheMeasuredAmplification) {
  std::vector<double> t, y;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-4);
  for (int k = 0; k < 3000; ++k) {
    t.push_back(k * 0.01);
    y.push_back(noise(rng));
  }
  SmoothingSpline s(t, kDefaultSmoothingHz);
  s.fit(0, y);
  double e1 = 0, e2 = 0;
  int n = 0;
  for (double tau = 2.0; tau < 28.0; tau += 1e-4, ++n) {
    const ShapeSample v = s.at(0, tau);
    e1 += v.d1 * v.d1;
    e2 += v.d2 * v.d2;
  }
  const NoiseGains g = noise_gains(s);
  std::printf("gains: velocity %.4g /s, acceleration %.4g /s²; measured %.4g, %.4g\n", g.velocity_per_m,
              g.acceleration_per_m, std::sqrt(e1 / n) / 1e-4, std::sqrt(e2 / n) / 1e-4);
  EXPECT_NEAR(std::sqrt(e1 / n) / 1e-4, g.velocity_per_m, 0.1 * g.velocity_per_m);
  EXPECT_NEAR(std::sqrt(e2 / n) / 1e-4, g.acceleration_per_m, 0.1 * g.acceleration_per_m);
}

// --- The file format -------------------------------------------------------------------------------

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("recorded_motion_test_" + name + ".csv");
  std::ofstream(p) << text;
  return p;
}

const char* kHeader = "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
std::string rows(int n, double t0 = 0) {
  std::string s;
  for (int k = 0; k < n; ++k) s += std::to_string(t0 + k * 0.01) + ",0,0,0,1,0,0,0\n";
  return s;
}

void expect_refused(const std::string& name, const std::string& text, int line, int column, const std::string& words) {
  const auto p = write_file(name, text);
  try {
    read_recording_csv(p);
    FAIL() << name << ": accepted";
  } catch (const RecordingError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.column(), column) << what;
    EXPECT_NE(what.find(p.string() + ":" + std::to_string(line) + ":" + std::to_string(column) + ": "), std::string::npos) << what;
    EXPECT_NE(what.find(words), std::string::npos) << what;
  }
}

TEST(RecordingFile, ReadsCommentsAndNormalisesSmallDeviations) {
  const auto p = write_file("good", std::string("# measured\n") + kHeader + rows(4) + "# end\n0.05,1,2,3,1.001,0,0,0\n");
  const Recording r = read_recording_csv(p);
  ASSERT_EQ(r.t_s.size(), 5u);
  EXPECT_EQ(r.position_m[4], Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(r.orientation[4].norm(), 1.0, 1e-15);
}

TEST(RecordingFile, BadFilesNameTheFileLineAndColumn) {
  expect_refused("not_a_number", std::string(kHeader) + rows(2) + "0.02,0,0,0,1,abc,0,0\n" + rows(2, 0.03), 4, 6,
                 "qx: 'abc' is not a finite number");
  expect_refused("not_increasing", std::string(kHeader) + rows(3) + "0.01,0,0,0,1,0,0,0\n", 5, 1, "strictly increasing");
  expect_refused("not_unit", std::string("# c\n") + kHeader + rows(3) + "0.05,0,0,0,1.1,0,0,0\n", 6, 5, "quaternion norm");
  expect_refused("too_few", std::string(kHeader) + rows(3), 4, 1, "at least 4");
  expect_refused("missing_header_column", "t_s,x_m,y_m,z_m,qw,qx,qy\n" + rows(4), 1, 8, "expected column 'qz'");
  expect_refused("missing_field", std::string(kHeader) + rows(2) + "0.02,0,0,0,1,0,0\n", 4, 8, "missing qz");
}

}  // namespace
