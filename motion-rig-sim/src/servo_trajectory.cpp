#include "hil/rig/servo_trajectory.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace hil::rig {

namespace {

// Bump when the servo model or its integration changes: old cache files then no longer match.
constexpr const char* kModelVersion = "dmc1410-servo v2";
constexpr char kFileMagic[8] = {'H', 'I', 'L', 'S', 'R', 'V', '0', '1'};

LawShape law_shape_of(hil::v1::MotionShape shape) {
  switch (shape) {
    case hil::v1::MOTION_SHAPE_ONE_MINUS_COS: return LawShape::one_minus_cos;
    case hil::v1::MOTION_SHAPE_SINE: return LawShape::sine;
    case hil::v1::MOTION_SHAPE_CYCLOIDAL: return LawShape::cycloidal;
    case hil::v1::MOTION_SHAPE_MINIMUM_JERK: return LawShape::minimum_jerk;
    default: throw std::invalid_argument("motion.shape: unsupported shape " + std::to_string(shape));
  }
}

void require_positive(double x, const char* field) {
  if (!(x > 0.0) || !std::isfinite(x)) throw std::invalid_argument(std::string("rig.servo.") + field + ": must be > 0");
}
void require_non_negative(double x, const char* field) {
  if (!(x >= 0.0) || !std::isfinite(x)) throw std::invalid_argument(std::string("rig.servo.") + field + ": must be >= 0");
}

std::mutex memory_mutex;
std::map<std::string, std::shared_ptr<const ServoTrajectory>>& memory() {
  static std::map<std::string, std::shared_ptr<const ServoTrajectory>> m;
  return m;
}

std::int64_t samples_for(std::int64_t end_ns, std::int64_t period_ns) { return end_ns / period_ns + 1; }

std::shared_ptr<const ServoTrajectory> read_cache_file(const std::filesystem::path& file, const std::string& key,
                                                       std::int64_t period_ns, std::int64_t needed) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return nullptr;
  char magic[8] = {};
  std::uint64_t key_size = 0, count = 0;
  std::int64_t period = 0;
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(&key_size), sizeof key_size);
  if (!in || std::memcmp(magic, kFileMagic, 8) != 0 || key_size != key.size()) return nullptr;
  std::string stored(key_size, '\0');
  in.read(stored.data(), static_cast<std::streamsize>(key_size));
  in.read(reinterpret_cast<char*>(&period), sizeof period);
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  if (!in || stored != key || period != period_ns || count < static_cast<std::uint64_t>(needed) || count > (1ULL << 32)) {
    return nullptr;
  }
  auto t = std::make_shared<ServoTrajectory>();
  t->key = key;
  t->period_ns = period;
  for (auto* v : {&t->position, &t->rate, &t->acceleration}) {
    v->resize(count);
    in.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(count * sizeof(double)));
  }
  if (!in) return nullptr;
  return t;
}

// Written under a temporary name and renamed: a reader never sees a half-written file, and two
// processes writing the same key write the same bytes.
void write_cache_file(const std::filesystem::path& file, const ServoTrajectory& t) {
  std::filesystem::create_directories(file.parent_path());
  // Unique per process and per writer within it (parallel in-process trials may write the same key).
  static std::atomic<unsigned> writers{0};
  const auto tmp = file.parent_path() / (file.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(writers.fetch_add(1)));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    const std::uint64_t key_size = t.key.size(), count = t.size();
    out.write(kFileMagic, 8);
    out.write(reinterpret_cast<const char*>(&key_size), sizeof key_size);
    out.write(t.key.data(), static_cast<std::streamsize>(key_size));
    out.write(reinterpret_cast<const char*>(&t.period_ns), sizeof t.period_ns);
    out.write(reinterpret_cast<const char*>(&count), sizeof count);
    for (const auto* v : {&t.position, &t.rate, &t.acceleration}) {
      out.write(reinterpret_cast<const char*>(v->data()), static_cast<std::streamsize>(count * sizeof(double)));
    }
    if (!out) throw std::runtime_error("rig: cannot write the trajectory cache file " + tmp.string());
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace

AxisLaw axis_law_for(const hil::v1::MotionLaw& law) {
  AxisLaw a;
  a.amplitude = law.kind() == hil::v1::MOTION_KIND_ROTATION ? law.amplitude_rad() : law.amplitude_m();
  a.shape.shape = law_shape_of(law.shape());
  a.shape.frequency_hz = law.frequency_hz();
  a.shape.periods = law.periods();
  a.shape.start_time_s = law.start_time_s();
  a.validate("motion");
  return a;
}

hil::v1::RigServo default_rig_servo() {
  const ServoOptions rotary = default_rotary_servo(), linear = default_linear_servo();
  hil::v1::RigServo s;
  s.set_gear_ratio(rotary.transmission.gear_ratio);
  s.set_payload_inertia_kg_m2(rotary.transmission.payload_inertia_kg_m2);
  s.set_drive_ratio_m_per_rad(linear.transmission.drive_ratio_m_per_rad);
  s.set_payload_mass_kg(linear.transmission.payload_mass_kg);
  s.set_coulomb_friction_nm(rotary.friction.coulomb_nm);
  s.set_viscous_friction_nm_s_per_rad(rotary.friction.viscous_nm_s_per_rad);
  s.set_current_limit_a(rotary.amplifier.current_limit_a);
  return s;
}

ServoOptions servo_options_for(const hil::v1::RigConfig& config) {
  const auto& law = config.law();
  const auto& s = config.servo();
  ServoOptions o;
  if (law.kind() == hil::v1::MOTION_KIND_ROTATION) {
    o = default_rotary_servo();
    require_positive(s.gear_ratio(), "gear_ratio");
    require_non_negative(s.payload_inertia_kg_m2(), "payload_inertia_kg_m2");
    o.transmission.gear_ratio = s.gear_ratio();
    o.transmission.payload_inertia_kg_m2 = s.payload_inertia_kg_m2();
  } else if (law.kind() == hil::v1::MOTION_KIND_TRANSLATION) {
    o = default_linear_servo();
    require_positive(s.drive_ratio_m_per_rad(), "drive_ratio_m_per_rad");
    require_non_negative(s.payload_mass_kg(), "payload_mass_kg");
    o.transmission.drive_ratio_m_per_rad = s.drive_ratio_m_per_rad();
    o.transmission.payload_mass_kg = s.payload_mass_kg();
  } else if (law.kind() == hil::v1::MOTION_KIND_COMBINED) {
    // Both axes must be valid; the rotary table's options stand for the pair here.
    servo_options_for(single_axis_config(config, AxisKind::linear));
    return servo_options_for(single_axis_config(config, AxisKind::rotary));
  } else {
    throw std::invalid_argument("rig.servo: only rotation, translation and combined laws run on the servo");
  }
  // The controller keeps the bench's tuning (gains and feed-forward of the nominal payload): a payload
  // that differs shows up as tracking error, as it would on the bench.
  require_non_negative(s.coulomb_friction_nm(), "coulomb_friction_nm");
  require_non_negative(s.viscous_friction_nm_s_per_rad(), "viscous_friction_nm_s_per_rad");
  require_positive(s.current_limit_a(), "current_limit_a");
  o.friction.coulomb_nm = s.coulomb_friction_nm();
  o.friction.viscous_nm_s_per_rad = s.viscous_friction_nm_s_per_rad();
  o.amplifier.current_limit_a = s.current_limit_a();
  validate(o);
  return o;
}

hil::v1::RigConfig single_axis_config(const hil::v1::RigConfig& config, AxisKind axis) {
  if (config.law().kind() != hil::v1::MOTION_KIND_COMBINED) return config;
  hil::v1::RigConfig c = config;
  auto* law = c.mutable_law();
  if (axis == AxisKind::rotary) {
    law->set_kind(hil::v1::MOTION_KIND_ROTATION);
    law->set_amplitude_m(0.0);
  } else {
    law->set_kind(hil::v1::MOTION_KIND_TRANSLATION);
    law->set_axis(config.law().translation_axis());
    law->set_amplitude_m(config.law().translation_amplitude_m());
    law->set_amplitude_rad(0.0);
  }
  law->set_translation_axis(hil::v1::AXIS_UNSPECIFIED);
  law->set_translation_amplitude_m(0.0);
  return c;
}

void check_servo_reach(const hil::v1::RigConfig& config) {
  if (config.law().kind() == hil::v1::MOTION_KIND_COMBINED) {
    check_servo_reach(single_axis_config(config, AxisKind::rotary));
    check_servo_reach(single_axis_config(config, AxisKind::linear));
    return;
  }
  const ServoOptions o = servo_options_for(config);
  const AxisLaw law = axis_law_for(config.law());
  // One period holds every extreme of a periodic law (checked whole, however short the run).
  check_law_within_reach(o, law.commanded(), law.shape.start_time_s,
                         law.shape.start_time_s + 1.0 / law.shape.frequency_hz, "motion");
}

std::string servo_trajectory_key(const hil::v1::RigConfig& config) {
  const ServoOptions o = servo_options_for(config);
  const AxisLaw law = axis_law_for(config.law());
  std::ostringstream k;
  k.precision(17);
  k << kModelVersion << "\nperiod_ns " << config.sample_period_ns() << "\nlaw kind " << config.law().kind()
    << " shape " << static_cast<int>(law.shape.shape) << " amplitude " << law.amplitude << " frequency_hz "
    << law.shape.frequency_hz << " periods " << law.shape.periods << " start_s " << law.shape.start_time_s
    << "\nmotor " << o.motor.kt_nm_per_a << ' ' << o.motor.rotor_inertia_kg_m2 << ' ' << o.motor.resistance_ohm << ' '
    << o.motor.ke_v_s_per_rad << "\namplifier " << o.amplifier.gain_a_per_v << ' ' << o.amplifier.supply_v << ' '
    << o.amplifier.current_limit_a << "\nfriction " << o.friction.viscous_nm_s_per_rad << ' ' << o.friction.coulomb_nm
    << ' ' << o.friction.coulomb_smoothing_rad_s << "\ntransmission " << static_cast<int>(o.transmission.kind) << ' '
    << o.transmission.gear_ratio << ' ' << o.transmission.payload_inertia_kg_m2 << ' '
    << o.transmission.drive_ratio_m_per_rad << ' ' << o.transmission.payload_mass_kg << "\nencoder "
    << o.encoder.counts_per_rev;
  const auto& g = o.controller;
  k << "\ncontroller " << g.kp << ' ' << g.kd << ' ' << g.ki << ' ' << g.pl << ' ' << g.velocity_feedforward_v_s_per_rad
    << ' ' << g.acceleration_feedforward_v_s2_per_rad << ' ' << g.integrator_limit_v << ' ' << g.dac_v_per_count << ' '
    << g.command_limit_v << ' ' << g.sample_period_ns << ' ' << g.quantise_dac << "\nsolver "
    << solver_method_name(o.solver.method) << ' ' << o.solver.relative_tolerance << ' ' << o.solver.absolute_tolerance_rad << ' ' << o.solver.absolute_tolerance_rad_s
    << ' ' << o.solver.max_steps_per_call << '\n';
  return k.str();
}

std::string servo_trajectory_file_name(const std::string& key) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : key) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char name[40];
  std::snprintf(name, sizeof name, "servo-%016llx.traj", static_cast<unsigned long long>(h));
  return name;
}

std::shared_ptr<const ServoTrajectory> compute_servo_trajectory(const hil::v1::RigConfig& config, std::int64_t end_ns) {
  if (config.sample_period_ns() <= 0) throw std::invalid_argument("rig: sample_period_ns must be > 0");
  if (end_ns < 0) throw std::invalid_argument("rig.duration_ns: must be >= 0");
  auto t = std::make_shared<ServoTrajectory>();
  t->key = servo_trajectory_key(config);
  t->period_ns = config.sample_period_ns();
  const std::int64_t n = samples_for(end_ns, t->period_ns);
  t->position.reserve(static_cast<std::size_t>(n));
  t->rate.reserve(static_cast<std::size_t>(n));
  t->acceleration.reserve(static_cast<std::size_t>(n));
  ServoAxis axis(servo_options_for(config), axis_law_for(config.law()).commanded());
  for (std::int64_t k = 0; k < n; ++k) {
    axis.advance_to(k * t->period_ns);
    const AxisSample s = axis.sample();
    t->position.push_back(s.position);
    t->rate.push_back(s.rate);
    t->acceleration.push_back(s.acceleration);
  }
  return t;
}

ServoTrajectoryBuilder::ServoTrajectoryBuilder(const hil::v1::RigConfig& config, std::int64_t end_ns,
                                               std::filesystem::path cache_dir)
    : end_ns_(end_ns), cache_dir_(std::move(cache_dir)) {
  if (config.sample_period_ns() <= 0) throw std::invalid_argument("rig: sample_period_ns must be > 0");
  if (end_ns < 0) throw std::invalid_argument("rig.duration_ns: must be >= 0");
  const std::string key = servo_trajectory_key(config);
  needed_ = samples_for(end_ns, config.sample_period_ns());
  {
    std::lock_guard lock(memory_mutex);
    auto it = memory().find(key);
    if (it != memory().end() && static_cast<std::int64_t>(it->second->size()) >= needed_) {
      stats_.source = TrajectoryCacheStats::Source::memory;
      trajectory_ = std::const_pointer_cast<ServoTrajectory>(it->second);
      return;
    }
  }
  if (!cache_dir_.empty()) {
    stats_.file = cache_dir_ / servo_trajectory_file_name(key);
    if (auto t = read_cache_file(stats_.file, key, config.sample_period_ns(), needed_)) {
      stats_.source = TrajectoryCacheStats::Source::file;
      trajectory_ = std::const_pointer_cast<ServoTrajectory>(t);
      std::lock_guard lock(memory_mutex);
      memory()[key] = trajectory_;
      return;
    }
  }
  stats_.source = TrajectoryCacheStats::Source::computed;
  trajectory_ = std::make_shared<ServoTrajectory>();
  trajectory_->key = key;
  trajectory_->period_ns = config.sample_period_ns();
  for (auto* v : {&trajectory_->position, &trajectory_->rate, &trajectory_->acceleration}) {
    v->reserve(static_cast<std::size_t>(needed_));
  }
  axis_ = std::make_unique<ServoAxis>(servo_options_for(config), axis_law_for(config.law()).commanded());
}

ServoTrajectoryBuilder::~ServoTrajectoryBuilder() = default;

void ServoTrajectoryBuilder::extend_to(std::int64_t t_ns) {
  if (!axis_) return;
  const auto start = std::chrono::steady_clock::now();
  ServoTrajectory& t = *trajectory_;
  const std::int64_t last = std::min(t_ns, end_ns_) / t.period_ns;  // last sample index wanted
  for (auto k = static_cast<std::int64_t>(t.size()); k <= last; ++k) {
    axis_->advance_to(k * t.period_ns);
    const AxisSample s = axis_->sample();
    t.position.push_back(s.position);
    t.rate.push_back(s.rate);
    t.acceleration.push_back(s.acceleration);
  }
  stats_.compute_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (static_cast<std::int64_t>(t.size()) < needed_) return;
  // Complete: share it with later runs of this process and, through the folder, of other processes.
  axis_.reset();
  if (!cache_dir_.empty()) write_cache_file(stats_.file, t);
  std::lock_guard lock(memory_mutex);
  memory()[t.key] = trajectory_;
}

std::shared_ptr<const ServoTrajectory> servo_trajectory(const hil::v1::RigConfig& config, std::int64_t end_ns,
                                                        const std::filesystem::path& cache_dir,
                                                        TrajectoryCacheStats* stats) {
  ServoTrajectoryBuilder builder(config, end_ns, cache_dir);
  builder.extend_to(end_ns);
  if (stats) *stats = builder.stats();
  return builder.shared();
}

void clear_servo_trajectory_memory() {
  std::lock_guard lock(memory_mutex);
  memory().clear();
}

}  // namespace hil::rig
