// Reuse of the servo's trajectory across a campaign's trials: computed incrementally or at once, from
// memory or from the cache folder, it is the same bits; a stale or damaged cache file is not used.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "hil/rig/servo_trajectory.hpp"

namespace {

using namespace hil::rig;

hil::v1::RigConfig bench_rotation() {
  hil::v1::RigConfig c;
  auto* law = c.mutable_law();
  law->set_kind(hil::v1::MOTION_KIND_ROTATION);
  law->set_axis(hil::v1::AXIS_Z);
  law->set_shape(hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  law->set_amplitude_rad(60.0 * std::numbers::pi / 180.0);
  law->set_frequency_hz(1.0);
  c.set_sample_period_ns(100'000);
  c.set_gravity_m_s2(9.80665);
  *c.mutable_servo() = default_rig_servo();
  c.mutable_servo()->set_enabled(true);
  return c;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("hil-traj-" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  return dir;
}

bool same_bits(const ServoTrajectory& a, const ServoTrajectory& b) {
  auto eq = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  return a.key == b.key && a.period_ns == b.period_ns && eq(a.position, b.position) && eq(a.rate, b.rate) &&
         eq(a.acceleration, b.acceleration);
}

constexpr std::int64_t kEnd = 300'000'000;  // 0.3 s: 3001 samples

TEST(ServoTrajectory, CacheFileAndMemoryGiveTheSameBitsAsAFreshComputation) {
  const auto c = bench_rotation();
  const auto fresh = compute_servo_trajectory(c, kEnd);
  ASSERT_EQ(fresh->size(), 3001u);
  const auto dir = scratch("reuse");
  clear_servo_trajectory_memory();
  TrajectoryCacheStats stats;
  const auto first = servo_trajectory(c, kEnd, dir, &stats);
  EXPECT_EQ(stats.source, TrajectoryCacheStats::Source::computed);
  ASSERT_TRUE(std::filesystem::exists(stats.file));
  EXPECT_TRUE(same_bits(*fresh, *first));

  const auto from_memory = servo_trajectory(c, kEnd, dir, &stats);
  EXPECT_EQ(stats.source, TrajectoryCacheStats::Source::memory);
  EXPECT_TRUE(same_bits(*fresh, *from_memory));

  clear_servo_trajectory_memory();  // as a new process would start
  const auto from_file = servo_trajectory(c, kEnd, dir, &stats);
  EXPECT_EQ(stats.source, TrajectoryCacheStats::Source::file);
  EXPECT_EQ(stats.compute_wall_s, 0.0);
  EXPECT_TRUE(same_bits(*fresh, *from_file));
  clear_servo_trajectory_memory();
}

TEST(ServoTrajectory, BuiltQuantumByQuantumIsTheSameAsAtOnce) {
  const auto c = bench_rotation();
  clear_servo_trajectory_memory();
  ServoTrajectoryBuilder builder(c, kEnd, {});
  for (std::int64_t t = 0; t < kEnd; t += 70'300'000) builder.extend_to(t);  // not on the sample grid
  builder.extend_to(kEnd);
  EXPECT_TRUE(same_bits(*compute_servo_trajectory(c, kEnd), builder.trajectory()));
  clear_servo_trajectory_memory();
}

TEST(ServoTrajectory, ALongerCachedRunServesAShorterOneWithItsPrefix) {
  const auto c = bench_rotation();
  const auto dir = scratch("prefix");
  clear_servo_trajectory_memory();
  servo_trajectory(c, kEnd, dir);
  clear_servo_trajectory_memory();
  TrajectoryCacheStats stats;
  const auto shorter = servo_trajectory(c, kEnd / 3, dir, &stats);
  EXPECT_EQ(stats.source, TrajectoryCacheStats::Source::file);
  const auto fresh = compute_servo_trajectory(c, kEnd / 3);
  ASSERT_GE(shorter->size(), fresh->size());
  EXPECT_EQ(std::memcmp(shorter->position.data(), fresh->position.data(), fresh->size() * sizeof(double)), 0);
  clear_servo_trajectory_memory();
}

TEST(ServoTrajectory, EveryServoParameterAndTheLawChangeTheKey) {
  const auto base = bench_rotation();
  const std::string key = servo_trajectory_key(base);
  auto other = base;
  other.mutable_servo()->set_payload_inertia_kg_m2(2e-3);
  EXPECT_NE(servo_trajectory_key(other), key);
  other = base;
  other.mutable_law()->set_frequency_hz(0.5);
  EXPECT_NE(servo_trajectory_key(other), key);
  other = base;
  other.mutable_servo()->set_coulomb_friction_nm(1e-3);
  EXPECT_NE(servo_trajectory_key(other), key);
  EXPECT_NE(servo_trajectory_file_name(servo_trajectory_key(other)), servo_trajectory_file_name(key));
  // The integration method shapes the bits too: the key names it.
  EXPECT_NE(key.find("\nsolver exact "), std::string::npos) << key;
  // The start pose and the device's own settings do not shape the axis' motion.
  other = base;
  other.mutable_law()->set_initial_pitch_rad(0.3);
  other.set_temperature_c(35.0);
  EXPECT_EQ(servo_trajectory_key(other), key);
}

TEST(ServoTrajectory, ADamagedOrForeignCacheFileIsRecomputed) {
  const auto c = bench_rotation();
  const auto dir = scratch("damaged");
  clear_servo_trajectory_memory();
  TrajectoryCacheStats stats;
  const auto good = servo_trajectory(c, kEnd, dir, &stats);
  const auto file = stats.file;
  std::filesystem::resize_file(file, std::filesystem::file_size(file) / 2);  // truncated
  clear_servo_trajectory_memory();
  const auto again = servo_trajectory(c, kEnd, dir, &stats);
  EXPECT_EQ(stats.source, TrajectoryCacheStats::Source::computed);
  EXPECT_TRUE(same_bits(*good, *again));
  // Another configuration's file under this name (a hash collision) is not taken for this one.
  auto other = c;
  other.mutable_servo()->set_payload_inertia_kg_m2(2e-3);
  const auto other_dir = scratch("foreign");
  clear_servo_trajectory_memory();
  servo_trajectory(other, kEnd, other_dir, &stats);
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(stats.file, file, std::filesystem::copy_options::overwrite_existing);
  clear_servo_trajectory_memory();
  const auto third = servo_trajectory(c, kEnd, dir, &stats);
  EXPECT_EQ(stats.source, TrajectoryCacheStats::Source::computed);
  EXPECT_TRUE(same_bits(*good, *third));
  clear_servo_trajectory_memory();
}

TEST(ServoTrajectory, BadServoParametersAreRejectedNamingTheField) {
  auto c = bench_rotation();
  c.mutable_servo()->set_gear_ratio(-1);
  try {
    servo_options_for(c);
    FAIL() << "accepted a negative gear ratio";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rig.servo.gear_ratio"), std::string::npos) << e.what();
  }
  c = bench_rotation();
  c.mutable_law()->set_kind(hil::v1::MOTION_KIND_LOCOMOTION);
  EXPECT_THROW(servo_options_for(c), std::invalid_argument);
  // 60 deg at 1 Hz as a full sine needs more than the 12 V supply (docs/motion-rig.md: reach).
  c = bench_rotation();
  c.mutable_law()->set_shape(hil::v1::MOTION_SHAPE_SINE);
  try {
    check_servo_reach(c);
    FAIL() << "accepted a law beyond the motor's reach";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("motion.rate", 0), 0u) << e.what();
  }
  c = bench_rotation();
  c.mutable_law()->set_amplitude_rad(-0.1);
  try {
    axis_law_for(c.law());
    FAIL() << "accepted a negative amplitude";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("motion.amplitude", 0), 0u) << e.what();
  }
}

}  // namespace
