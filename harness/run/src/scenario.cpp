#include "hil/run/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <set>
#include <unistd.h>

#include "hil/device/device_node.hpp"
#include "hil/device/rng.hpp"
#include "hil/analysis/calibration.hpp"
#include "hil/run/fault_section.hpp"
#include "hil/run/radio_section.hpp"
#include "hil/run/yaml_fields.hpp"
#include "hil/rig/motion_law.hpp"
#include "hil/rig/locomotion.hpp"
#include "hil/rig/recorded_motion.hpp"
#include "hil/rig/rig_node.hpp"
#include "hil/rig/servo_trajectory.hpp"
#include "hil/rig/truth_source.hpp"

namespace hil::harness {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kStandardGravity_m_s2 = 9.80665;

hil::v1::Axis parse_axis(const std::string& axis) {
  return axis == "x" ? hil::v1::AXIS_X : axis == "y" ? hil::v1::AXIS_Y : hil::v1::AXIS_Z;
}

void read_channel(Fields f, hil::v1::AnalogChannel& c) {
  c.set_name(f.required<std::string>("name"));
  const auto kind = f.choice("kind", {"accelerometer", "gyroscope", "thermal"});
  c.set_mux_input(static_cast<uint32_t>(f.number("mux_input", 0, 6)));
  c.set_null_v(f.number("null_v", 0, 50));
  c.set_amplifier_reference_v(f.number("amplifier_reference_v", -50, 50));
  c.set_dac_channel(static_cast<int32_t>(f.number("dac_channel", -1, 2, -1.0)));
  // Error ranges of the paper's simulation (II.E); each trial draws within them. Absent: no such error.
  c.set_sensitivity_error_range(f.number("sensitivity_error_range", 0, 0.5, 0.0));
  c.set_misalignment_range_rad(f.number("misalignment_range_deg", 0, 10, 0.0) * kDegToRad);
  if (kind == "accelerometer") {
    c.set_kind(hil::v1::CHANNEL_KIND_ACCELEROMETER);
    c.set_axis(parse_axis(f.choice("axis", {"x", "y", "z"})));
    c.set_sensitivity_v_per_unit(f.number("sensitivity_mv_per_g", 1e-6, 1e6) * 1e-3 / kStandardGravity_m_s2);
    const double range_m_s2 = f.number("range_g", 1e-3, 1e4) * kStandardGravity_m_s2;
    c.set_range_min_unit(-range_m_s2);
    c.set_range_max_unit(range_m_s2);
    c.set_noise_rms_unit(f.number("noise_rms_m_s2", 0, 1e3));
    c.set_offset_range_unit(f.number("offset_range_m_s2", 0, 100, 0.0));
    c.set_cross_axis_range(f.number("cross_axis_range", 0, 0.2, 0.0));
    c.set_position_error_range_m(f.number("position_error_range_mm", 0, 100, 0.0) * 1e-3);
    if (f.has("position_mm")) {
      for (const double x : f.numbers("position_mm", 3, "must be [x, y, z] in mm")) c.add_position_m(x * 1e-3);
    }
  } else if (kind == "gyroscope") {
    c.set_kind(hil::v1::CHANNEL_KIND_GYROSCOPE);
    c.set_axis(parse_axis(f.choice("axis", {"x", "y", "z"})));
    c.set_sensitivity_v_per_unit(f.number("sensitivity_mv_per_deg_s", 1e-6, 1e6) * 1e-3 / kDegToRad);
    const double range_rad_s = f.number("range_deg_s", 1e-3, 1e5) * kDegToRad;
    c.set_range_min_unit(-range_rad_s);
    c.set_range_max_unit(range_rad_s);
    c.set_noise_rms_unit(f.number("noise_rms_deg_s", 0, 1e3) * kDegToRad);
    c.set_offset_range_unit(f.number("offset_range_deg_s", 0, 1e3, 0.0) * kDegToRad);
    c.set_thermal_offset_range_unit_per_c(f.number("thermal_offset_range_deg_s_per_c", 0, 100, 0.0) * kDegToRad);
    c.set_thermal_drift_unit_per_c(f.number("thermal_drift_deg_s_per_c", -100, 100, 0.0) * kDegToRad);
    c.set_thermal_drift_law(f.choice("thermal_drift_law", {"linear", "eq6"}, "linear") == "eq6"
                                ? hil::v1::THERMAL_DRIFT_LAW_EQ6 : hil::v1::THERMAL_DRIFT_LAW_LINEAR);
    c.set_cross_axis_range(f.number("cross_axis_range", 0, 0.2, 0.0));
  } else {
    c.set_kind(hil::v1::CHANNEL_KIND_THERMAL);
    c.set_sensitivity_v_per_unit(f.number("sensitivity_mv_per_k", 1e-6, 1e6) * 1e-3);
    c.set_input_at_null(f.number("null_at_c", -273.15, 1000));
    const YAML::Node range_at = f.has("range_c") ? f.raw("range_c") : YAML::Node();
    const auto range = f.numbers("range_c", 2, "must be [min, max] in °C");
    c.set_range_min_unit(range[0]);
    c.set_range_max_unit(range[1]);
    if (!(c.range_min_unit() < c.range_max_unit())) f.fail(range_at, f.name("range_c"), "min must be below max");
    c.set_noise_rms_unit(f.number("noise_rms_k", 0, 1e3));
    c.set_offset_range_unit(f.number("offset_range_k", 0, 100, 0.0));
  }
  f.finish();
}


// ---------------------------------------------------------------------------------------------------
// Rig fidelity: calibration motions, locomotion tasks, the servo, the VICON reference, the board layout
// (docs/scenarios.md). Kept apart from the core loader above.

// motion.kind calibration_faces / calibration_rates / locomotion: the fields of each program.
void read_motion_program(Fields& m, const std::string& kind, uint64_t seed, hil::v1::MotionLaw& law) {
  if (kind == "calibration_faces") {
    law.set_kind(hil::v1::MOTION_KIND_CALIBRATION_FACES);
    law.set_calibration_dwell_s(m.number("dwell_s", 1e-3, 3600, 6.0));  // paper II.D: 6 s per face
    law.set_calibration_turn_s(m.number("turn_s", 1e-3, 3600, 2.0));
    return;
  }
  if (kind == "calibration_rates") {
    law.set_kind(hil::v1::MOTION_KIND_CALIBRATION_RATES);
    std::vector<double> rates_deg_s = {10, 20, 30, 40, 50, 60};  // paper II.D: 10 to 60 deg/s
    if (m.has("rates_deg_s")) {
      const YAML::Node at = m.raw("rates_deg_s");
      if (!at.IsSequence() || at.size() == 0) m.fail(at, m.name("rates_deg_s"), "must be a list of rates in deg/s");
      rates_deg_s.clear();
      for (size_t i = 0; i < at.size(); ++i) {
        double r = 0;
        try {
          r = at[i].as<double>();
        } catch (const YAML::Exception&) {
          m.fail(at[i], m.name("rates_deg_s") + "[" + std::to_string(i) + "]", "must be a number, got '" + at[i].Scalar() + "'");
        }
        if (!(r > 0 && r <= 300)) {
          m.fail(at[i], m.name("rates_deg_s") + "[" + std::to_string(i) + "]",
                 "must be in (0, 300] (both directions are run), got " + at[i].Scalar());
        }
        rates_deg_s.push_back(r);
      }
    }
    for (const double r : rates_deg_s) law.add_calibration_rates_rad_s(r * kDegToRad);
    law.set_calibration_dwell_s(m.number("plateau_s", 1e-3, 3600, 6.0));
    law.set_calibration_ramp_s(m.number("ramp_s", 1e-3, 3600, 1.0));
    law.set_calibration_rest_s(m.number("rest_s", 1e-3, 3600, 1.0));
    law.set_calibration_turn_s(m.number("turn_s", 1e-3, 3600, 2.0));
    return;
  }
  // A locomotion task: the subject's parameters drawn from the scenario's seed (or the nominal subject),
  // then any parameter the scenario sets.
  law.set_kind(hil::v1::MOTION_KIND_LOCOMOTION);
  const YAML::Node task_at = m.has("task") ? m.raw("task") : m.raw("kind");
  const auto task_name = m.choice("task", {"sit_to_stand", "stand_to_sit", "gait_initiation"});
  const auto task = hil::rig::locomotion_task_from_name(task_name, m.name("task"));
  const bool variability = m.optional<bool>("variability", true);
  const auto subject = static_cast<uint64_t>(m.whole_number("subject", 0, 1e9, 0.0));
  hil::rig::LocomotionParams p =
      variability ? hil::rig::draw_subject(task, seed, subject) : hil::rig::nominal_locomotion(task);
  // A parameter the scenario sets is checked at its own line against the task's range (II.D's subjects).
  const hil::rig::LocomotionRanges ranges = hil::rig::locomotion_ranges(task);
  const auto task_parameter = [&](const std::string& key, const hil::rig::ParameterRange& range, double scale,
                                  double drawn) {
    if (!m.has(key)) return drawn;
    const double lo = range.min / scale, hi = range.max / scale;
    return m.number(key, lo, hi) * scale;  // "must be in [lo, hi]", named and at its line
  };
  p.duration_s = task_parameter("duration_s", ranges.duration_s, 1.0, p.duration_s);
  p.peak_pitch_rad = task_parameter("peak_pitch_deg", ranges.peak_pitch_rad, kDegToRad, p.peak_pitch_rad);
  p.anteroposterior_m = task_parameter("anteroposterior_m", ranges.anteroposterior_m, 1.0, p.anteroposterior_m);
  p.vertical_m = task_parameter("vertical_m", ranges.vertical_m, 1.0, p.vertical_m);
  try {
    hil::rig::validate(p);
  } catch (const std::invalid_argument& e) {
    m.fail(task_at, m.name("task"), e.what());
  }
  law.set_locomotion_task(task == hil::rig::LocomotionTask::sit_to_stand   ? hil::v1::LOCOMOTION_TASK_SIT_TO_STAND
                          : task == hil::rig::LocomotionTask::stand_to_sit ? hil::v1::LOCOMOTION_TASK_STAND_TO_SIT
                                                                           : hil::v1::LOCOMOTION_TASK_GAIT_INITIATION);
  law.set_locomotion_duration_s(p.duration_s);
  law.set_locomotion_peak_pitch_rad(p.peak_pitch_rad);
  law.set_locomotion_peak_pitch_fraction(p.peak_pitch_fraction);
  law.set_locomotion_anteroposterior_m(p.anteroposterior_m);
  law.set_locomotion_vertical_m(p.vertical_m);
  law.set_locomotion_vertical_onset_fraction(p.vertical_onset_fraction);
}

// motion.kind combined: a rotation (axis, amplitude_deg) and a translation (translation_axis,
// amplitude_m) at once, with the same shape and timing; the table rides on the carriage.
void read_combined_translation(Fields& m, hil::v1::MotionLaw& law) {
  law.set_amplitude_rad(m.number("amplitude_deg", 0, 360) * kDegToRad);
  law.set_translation_axis(parse_axis(m.choice("translation_axis", {"x", "y", "z"})));
  law.set_translation_amplitude_m(m.number("amplitude_m", 0, 10));
}

// rig: the servo in the loop (docs/motion-rig.md: servo model). Off by default: the paper's Tables I/II
// are simulations of the commanded law; its bench (Table III) turns it on.
void read_rig_section(Fields r, hil::v1::RigConfig& rig) {
  const hil::v1::RigServo d = hil::rig::default_rig_servo();
  auto* servo = rig.mutable_servo();
  servo->set_enabled(r.optional<bool>("servo", false));
  servo->set_gear_ratio(r.number("gear_ratio", 1e-3, 1e4, d.gear_ratio()));
  servo->set_payload_inertia_kg_m2(r.number("payload_inertia_kg_m2", 0, 10, d.payload_inertia_kg_m2()));
  servo->set_drive_ratio_m_per_rad(r.number("drive_ratio_m_per_rad", 1e-5, 10, d.drive_ratio_m_per_rad()));
  servo->set_payload_mass_kg(r.number("payload_mass_kg", 0, 1000, d.payload_mass_kg()));
  servo->set_coulomb_friction_nm(r.number("coulomb_friction_nm", 0, 10, d.coulomb_friction_nm()));
  servo->set_viscous_friction_nm_s_per_rad(r.number("viscous_friction_nm_s_per_rad", 0, 10, d.viscous_friction_nm_s_per_rad()));
  servo->set_current_limit_a(r.number("current_limit_a", 1e-3, 100, d.current_limit_a()));
  r.finish();
}

// output.vicon: the virtual stereophotogrammetric reference (docs/motion-rig.md: VICON).
hil::rig::ViconOptions read_vicon(Fields v, uint64_t seed) {
  hil::rig::ViconOptions o;
  o.seed = seed;
  o.marker_noise_sd_m = v.number("marker_noise_sd_m", 0, 1e-2, o.marker_noise_sd_m);
  o.trigger_offset_ns = std::llround(v.number("trigger_offset_ms", -1000, 1000, 0.0) * 1e6);
  v.finish();
  return o;
}

// A board layout file: the six inertial sensors' positions and sensitive axes on the board, applied to
// the profile's channels of the same names.
void apply_board_layout(const std::filesystem::path& file, hil::v1::DeviceProfile& profile) {
  Fields top(parse_file(file), "", file);
  top.required<std::string>("name");
  const YAML::Node size_at = top.has("size_mm") ? top.raw("size_mm") : YAML::Node();
  const auto size = top.numbers("size_mm", 3, "must be [x, y, z] in mm (the paper's board: 40 x 50)");
  const double half_x_m = 0.5e-3 * size[0], half_y_m = 0.5e-3 * size[1], half_z_m = 0.5e-3 * size[2];
  if (!(half_x_m > 0 && half_y_m > 0 && half_z_m >= 0)) top.fail(size_at, "size_mm", "must be positive");
  const YAML::Node sensors = top.raw("sensors");
  if (!sensors || !sensors.IsSequence()) top.fail(sensors ? sensors : YAML::Node(), "sensors", "must be a list");
  std::set<std::string> seen;
  for (size_t i = 0; i < sensors.size(); ++i) {
    Fields f(sensors[i], "sensors[" + std::to_string(i) + "]", file);
    const YAML::Node name_at = f.has("name") ? f.raw("name") : sensors[i];
    const auto name = f.required<std::string>("name");
    hil::v1::AnalogChannel* channel = nullptr;
    for (auto& c : *profile.mutable_channels()) {
      if (c.name() == name) channel = &c;
    }
    if (channel == nullptr || channel->kind() == hil::v1::CHANNEL_KIND_THERMAL) {
      f.fail(name_at, f.name("name"), "no accelerometer or gyroscope '" + name + "' in profile " + profile.name());
    }
    if (!seen.insert(name).second) f.fail(name_at, f.name("name"), "'" + name + "' is listed twice");
    channel->set_axis(parse_axis(f.choice("axis", {"x", "y", "z"})));
    const YAML::Node at = f.has("position_mm") ? f.raw("position_mm") : YAML::Node();
    double p[3];
    const auto mm = f.numbers("position_mm", 3, "must be [x, y, z] in mm");
    for (size_t k = 0; k < 3; ++k) p[k] = mm[k] * 1e-3;
    if (std::abs(p[0]) > half_x_m || std::abs(p[1]) > half_y_m || std::abs(p[2]) > half_z_m) {
      f.fail(at, f.name("position_mm"), "lies outside the board (size_mm, centred on the device origin)");
    }
    // Only an accelerometer's position matters (its lever arm); a gyroscope's is recorded, not used.
    channel->clear_position_m();
    for (double x : p) channel->add_position_m(x);
    f.finish();
  }
  top.finish();
  try {
    hil::device::validate_profile(profile);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, sensors.Mark().line + 1, "sensors", e.what());
  }
}

// Records a file the scenario reads (Scenario::input_files) and returns it.
const std::filesystem::path& input(Scenario& s, const std::string& field, const std::filesystem::path& path) {
  s.input_files.push_back({field, path});
  return path;
}

// The law's own checks, and the servo's reach when it is on ("rate above the motor's reach").
void check_rig(const std::filesystem::path& file, int motion_line, int rig_line, const Scenario& s) {
  try {
    hil::rig::make_commanded_source(s.rig);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, motion_line, "motion", e.what());
  }
  if (!s.rig.servo().enabled()) return;
  try {
    hil::rig::servo_options_for(s.rig);
  } catch (const std::invalid_argument& e) {
    std::string what = e.what();
    if (what.starts_with("rig.servo: ")) what = what.substr(11);
    throw ConfigError(file, rig_line, "rig.servo", what);
  }
  try {
    hil::rig::check_servo_reach(s.rig);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, motion_line, "motion",
                      std::string("rig.servo is on and cannot follow this law: ") + e.what() +
                          "; lower the amplitude or motion.frequency_hz");
  }
}

// One downlink command's name and arguments, encoded as in docs/radio-protocol.md "Downlink".
void read_command_fields(Fields& c, const std::string& path, const YAML::Node& entry, ScheduledCommand& command) {
  command.command = c.choice("command", {"start", "stop", "set_rate", "set_scan_period_us", "read_nvm", "write_nvm",
                                         "reset", "watchdog_test", "raw"});
  auto u16 = [](std::vector<std::uint8_t>& out, unsigned v) {
    out.push_back(static_cast<std::uint8_t>(v & 0xFF));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
  };
  auto bytes_of = [&](const std::string& key, size_t max) {
    const YAML::Node at = c.raw(key);
    if (!at || !at.IsSequence() || at.size() == 0 || at.size() > max) {
      c.fail(at ? at : entry, path + "." + key, "must be a list of 1.." + std::to_string(max) + " bytes");
    }
    std::vector<std::uint8_t> out;
    for (const auto& b : at) {
      int v = -1;
      try {
        v = b.as<int>();
      } catch (const YAML::Exception&) {
      }
      if (v < 0 || v > 255) c.fail(b, path + "." + key, "bytes must be 0..255, got '" + b.Scalar() + "'");
      out.push_back(static_cast<std::uint8_t>(v));
    }
    return out;
  };
  const std::string& name = command.command;
  if (name == "start") {
    command.type = 0x8;
  } else if (name == "stop") {
    command.type = 0x9;
  } else if (name == "set_rate") {
    // A sample rate in Hz; the firmware takes the scan period in µs.
    command.type = 0xA;
    const double hz = c.number("value", 1, 1e6);
    u16(command.payload, static_cast<unsigned>(std::min(65535.0, std::round(1e6 / hz))));
  } else if (name == "set_scan_period_us") {
    command.type = 0xA;
    u16(command.payload, static_cast<unsigned>(c.number("value", 0, 65535)));
  } else if (name == "read_nvm") {
    command.type = 0xB;
    u16(command.payload, static_cast<unsigned>(c.number("offset", 0, 65535)));
    command.payload.push_back(static_cast<std::uint8_t>(c.number("length", 0, 255)));
  } else if (name == "write_nvm") {
    command.type = 0xC;
    u16(command.payload, static_cast<unsigned>(c.number("offset", 0, 65535)));
    const auto data = bytes_of("data", 64);
    command.payload.insert(command.payload.end(), data.begin(), data.end());
  } else if (name == "reset") {
    command.type = 0xD;
    command.payload.push_back(static_cast<std::uint8_t>(c.number("key", 0, 255, 0xA5)));
  } else if (name == "watchdog_test") {
    command.type = 0xE;
    command.payload.push_back(static_cast<std::uint8_t>(c.number("key", 0, 255, 0x5A)));
  } else {
    command.payload = bytes_of("bytes", 300);  // sent as they are: for malformed-command tests
  }
}

// The `firmware:` section and the `commands:` list (docs/scenarios.md, "Firmware"), apart from the rest
// of the scenario so that the rig's and the firmware's parts of the file stay separate.
void read_firmware_sections(Fields& top, FirmwareScenario& fw) {
  const std::filesystem::path& file = top.file();
  if (top.has("firmware")) {
    Fields f = top.child("firmware");
    if (f.has("nvm")) {
      const YAML::Node at = f.raw("nvm");
      const auto nvm = f.required<std::string>("nvm");
      if (nvm == "profile") {
        fw.nvm = FirmwareScenario::Nvm::profile;
      } else if (nvm == "corrupt") {
        fw.nvm = FirmwareScenario::Nvm::corrupt;
      } else if (nvm == "missing") {
        fw.nvm = FirmwareScenario::Nvm::missing;
      } else {
        fw.nvm = FirmwareScenario::Nvm::file;
        fw.nvm_file = file.parent_path() / nvm;
        if (const auto problem = not_a_regular_file(fw.nvm_file); problem == "does not exist") {
          f.fail(at, "firmware.nvm", "must be profile, corrupt, missing or an image file; no file " + fw.nvm_file.string());
        } else if (!problem.empty()) {
          f.fail(at, "firmware.nvm", fw.nvm_file.string() + " " + problem);
        }
      }
    }
    fw.thermal_zeroing = f.optional<bool>("thermal_zeroing", false);
    fw.battery_v = f.number("battery_v", 0, 20, 0.0);
    f.finish();
  }
  if (top.has("downlink")) {
    Fields d = top.child("downlink");
    fw.retransmission.ack_timeout_s = d.number("ack_timeout_s", 0.001, 60, fw.retransmission.ack_timeout_s);
    fw.retransmission.retries = static_cast<unsigned>(d.whole_number("retries", 0, 10, fw.retransmission.retries));
    d.finish();
  }
  if (!top.has("commands")) return;
  const YAML::Node list = top.raw("commands");
  if (!list.IsSequence()) top.fail(list, "commands", "must be a list of {at_s, command, ...}");
  double previous_s = 0;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = "commands[" + std::to_string(i) + "]";
    Fields c(list[i], path, file);
    ScheduledCommand command;
    command.line = c.line();
    command.at_s = c.number("at_s", 0, 86400);
    if (command.at_s < previous_s) c.fail(list[i]["at_s"], path + ".at_s", "commands must be in time order");
    previous_s = command.at_s;
    read_command_fields(c, path, list[i], command);
    c.finish();
    fw.commands.push_back(std::move(command));
  }
}

}  // namespace

ConfigError::ConfigError(const std::filesystem::path& file, int line, const std::string& field, const std::string& message)
    : std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + field + ": " + message),
      field_(field),
      line_(line) {}

std::filesystem::path default_profiles_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "share/hil/profiles";
  return exe.parent_path().parent_path() / "share" / "hil" / "profiles";
}

hil::v1::DeviceProfile load_profile(const std::filesystem::path& file) {
  Fields top(parse_file(file), "", file);
  hil::v1::DeviceProfile p;
  p.set_name(top.required<std::string>("name"));
  p.set_supply_v(top.number("supply_v", 0.1, 50));
  p.set_analog_step_ns(static_cast<int64_t>(top.number("analog_step_ns", 1000, 100000)));
  {
    Fields a = top.child("amplifier");
    p.set_amplifier_gain(a.number("gain", 0.01, 1e4));
    p.set_amplifier_output_mid_v(a.number("output_mid_v", -50, 50));
    p.set_amplifier_rail_low_v(a.number("rail_low_v", -50, 50));
    p.set_amplifier_rail_high_v(a.number("rail_high_v", -50, 50));
    p.set_amplifier_offset_range_v(a.number("offset_range_mv", 0, 100, 0.0) * 1e-3);
    p.set_amplifier_gain_error_range(a.number("gain_error_range", 0, 0.4, 0.0));
    if (!(p.amplifier_rail_low_v() < p.amplifier_rail_high_v())) a.fail(YAML::Node(), a.name("rail_high_v"), "must be above rail_low_v");
    a.finish();
  }
  {
    Fields f = top.child("filter");
    p.set_filter_cutoff_hz(f.number("cutoff_hz", 0.01, 1e5));
    p.set_filter_q(f.number("q", 0.05, 100));
    p.set_filter_resistor_tolerance(f.number("resistor_tolerance", 0, 0.4, 0.0));
    p.set_filter_capacitor_tolerance(f.number("capacitor_tolerance", 0, 0.4, 0.0));
    f.finish();
  }
  {
    Fields a = top.child("adc");
    p.set_adc_bits(static_cast<uint32_t>(a.number("bits", 12, 12)));
    p.set_adc_reference_v(a.number("reference_v", 0.1, 50));
    p.set_adc_clock_hz(a.number("clock_hz", 1e3, 1e9));
    p.set_adc_offset_range_lsb(a.number("offset_range_lsb", 0, 100, 0.0));
    p.set_adc_gain_error_range(a.number("gain_error_range", 0, 0.2, 0.0));
    p.set_adc_reference_error_range(a.number("reference_error_range", 0, 0.2, 0.0));
    p.set_adc_inl_bow_range_lsb(a.number("inl_bow_range_lsb", 0, 100, 0.0));
    p.set_adc_dnl_rms_lsb(a.number("dnl_rms_lsb", 0, 2, 0.0));
    p.set_adc_aperture_delay_ns(a.number("aperture_delay_ns", 0, 1e4, 0.0));
    p.set_adc_aperture_jitter_rms_ns(a.number("aperture_jitter_rms_ns", 0, 1e4, 0.0));
    a.finish();
  }
  {
    Fields d = top.child("dac");
    p.set_dac_reference_v(d.number("reference_v", 0.1, 50));
    p.set_dac_trim_span_v(d.number("trim_span_v", 0, 50));
    d.finish();
  }
  if (top.has("thermal")) {
    Fields t = top.child("thermal");
    p.set_thermal_time_constant_s(t.number("time_constant_s", 0, 1e6, 0.0));
    p.set_self_heating_c(t.number("self_heating_c", -50, 50, 0.0));
    t.finish();
  }
  p.set_uart_baud(static_cast<uint32_t>(top.number("uart_baud", 300, 1e7)));
  {
    Fields r = top.child("radio");
    p.set_radio_bit_rate_bps(static_cast<uint32_t>(r.number("bit_rate_bps", 300, 1e8)));
    p.set_modem_buffer_bytes(static_cast<uint32_t>(r.number("modem_buffer_bytes", 1, 1e6)));
    if (r.has("channel")) r.raw("channel");  // the channel's defaults: read with the scenario's radio section
    r.finish();
  }
  const YAML::Node channels = top.raw("channels");
  if (!channels || !channels.IsSequence()) {
    throw ConfigError(file, top.line(), "channels", "required list of the 7 analog chains is missing");
  }
  for (size_t i = 0; i < channels.size(); ++i) {
    read_channel(Fields(channels[i], "channels[" + std::to_string(i) + "]", file), *p.add_channels());
  }
  top.finish();
  try {
    hil::device::validate_profile(p);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, channels.Mark().line + 1, "channels", e.what());
  }
  return p;
}

namespace {

// ---------------------------------------------------------------------------------------------------
// The scenario file, one reader per section. The run fields' rules are here once, for the file and for
// the command line's overrides (RunOverrides) alike.

constexpr Range kDurationRange{1e-3, 86400, "s"};  // 1 ms is 10 analog steps at the slowest allowed (0.1 ms)
constexpr Range kQuantumRange{0.1, 1000, "ms"};
const std::string kSeedRule = "must be a non-negative integer in [0, 18446744073709551615]";
// The name becomes the run's folder (runs/<name>-seed<N>): no separators, no "..", no leading dot or dash.
const std::string kNameRule = "must be 1 to 128 letters, digits, '.', '_' or '-', starting with a letter or digit";

bool is_safe_name(const std::string& name) {
  auto ok = [](char c, bool first) {
    return std::isalnum(static_cast<unsigned char>(c)) || (!first && (c == '.' || c == '_' || c == '-'));
  };
  if (name.empty() || name.size() > 128) return false;
  for (size_t i = 0; i < name.size(); ++i) {
    if (!ok(name[i], i == 0)) return false;
  }
  return true;
}

// Decimal digits only: strtoull would take "-1" (as 2^64 - 1), " 1" and "0x10".
std::optional<uint64_t> decimal_u64(const std::string& text) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;  // too big
  return value;
}

// A number typed on the command line, with the file's range: the message the file would give.
double option_number(const std::string& option, const std::string& text, const Range& range) {
  char* end = nullptr;
  const double x = text.empty() || std::isspace(static_cast<unsigned char>(text[0])) ? 0 : std::strtod(text.c_str(), &end);
  if (end == nullptr || *end != '\0') throw OptionError(option + ": must be a number, got '" + text + "'");
  if (const auto problem = range_problem(x, range, text); !problem.empty()) throw OptionError(option + ": " + problem);
  return x;
}

// name, duration_s, seed: the run's identity and length. The file's values are checked even when an
// option replaces them, so a file never holds a value that only works with an option.
void read_run_fields(Fields& top, const RunOverrides& overrides, Scenario& s) {
  const YAML::Node name_at = top.has("name") ? top.raw("name") : YAML::Node();
  s.name = top.required<std::string>("name");
  if (!is_safe_name(s.name)) {
    // A name of a megabyte is quoted by its start: the message stays a line.
    const std::string shown = s.name.size() > 64 ? s.name.substr(0, 64) + "... (" + std::to_string(s.name.size()) + " characters)" : s.name;
    top.fail(name_at, "name", kNameRule + " (it names the run's folder), got '" + shown + "'");
  }
  s.duration_s = top.number("duration_s", kDurationRange);
  if (overrides.duration_s) s.duration_s = option_number("--duration", *overrides.duration_s, kDurationRange);
  if (!top.has("seed")) throw ConfigError(top.file(), top.line(), "seed", "required field is missing");
  const YAML::Node seed = top.raw("seed");
  const auto file_seed = seed.IsScalar() ? decimal_u64(seed.Scalar()) : std::nullopt;
  if (!file_seed) top.fail(seed, "seed", kSeedRule + ", got '" + seed.Scalar() + "'");
  s.seed = overrides.seed ? parse_seed_option("--seed", *overrides.seed) : *file_seed;
}

// quantum_ms: in range, and a whole number of the profile's analog steps (so read after the profile).
void read_quantum(Fields& top, const RunOverrides& overrides, Scenario& s) {
  const int64_t step_ns = s.profile.analog_step_ns();
  const std::string multiple = "must be a multiple of the profile's analog step (" + std::to_string(step_ns) + " ns)";
  const bool in_file = top.has("quantum_ms");
  const YAML::Node at = in_file ? top.raw("quantum_ms") : top.raw("device");  // the default fails at the profile
  s.quantum_ns = static_cast<int64_t>(std::llround(top.number("quantum_ms", kQuantumRange, 250.0) * 1e6));
  if (s.quantum_ns % step_ns != 0) top.fail(at, "quantum_ms", multiple + ", got " + (in_file ? at.Scalar() : "the default 250"));
  if (!overrides.quantum_ms) return;
  const double q = option_number("--quantum-ms", *overrides.quantum_ms, kQuantumRange);
  s.quantum_ns = static_cast<int64_t>(std::llround(q * 1e6));
  if (s.quantum_ns % step_ns != 0) throw OptionError("--quantum-ms: " + multiple + ", got " + *overrides.quantum_ms);
}

// A file a field names: `value` in `dir` when it is a bare name, else a path relative to the scenario.
std::filesystem::path named_file(const Fields& f, const std::string& value, const std::filesystem::path& dir) {
  const bool is_path = value.find('/') != std::string::npos || value.ends_with(".yaml");
  return is_path ? f.file().parent_path() / value : dir / (value + ".yaml");
}

// Refuses a file that is missing (`missing` says so) or not a regular file, at the field that names it.
void require_file(Fields& f, const YAML::Node& at, const std::string& field, const std::filesystem::path& file,
                  const std::string& missing) {
  const auto problem = not_a_regular_file(file);
  if (problem == "does not exist") f.fail(at, field, missing);
  if (!problem.empty()) f.fail(at, field, file.string() + " " + problem);
}

// device: the profile, then the board layout applied to it.
void read_device_section(Fields& top, const std::filesystem::path& profiles_dir, Scenario& s) {
  Fields device = top.child("device");
  const YAML::Node at = device.has("profile") ? device.raw("profile") : YAML::Node();
  const auto profile = device.required<std::string>("profile");
  s.profile_file = named_file(device, profile, profiles_dir);
  require_file(device, at, "device.profile", s.profile_file,
               "no profile '" + profile + "' (looked for " + s.profile_file.string() + ")");
  std::string layout;
  const bool has_layout = device.has("board_layout");
  const YAML::Node layout_at = has_layout ? device.raw("board_layout") : YAML::Node();
  if (has_layout) layout = device.required<std::string>("board_layout");
  device.finish();
  s.profile = load_profile(input(s, "device.profile", s.profile_file));
  if (layout.empty()) return;
  s.board_layout_file = named_file(device, layout, profiles_dir);
  require_file(device, layout_at, "device.board_layout", s.board_layout_file,
               "no board layout '" + layout + "' (looked for " + s.board_layout_file.string() + ")");
  apply_board_layout(input(s, "device.board_layout", s.board_layout_file), s.profile);
}

// motion.kind static, rotation, translation, combined: the periodic laws.
void read_periodic_law(Fields& m, const std::string& kind, hil::v1::MotionLaw& law) {
  if (kind == "static") {
    law.set_kind(hil::v1::MOTION_KIND_STATIC);
    return;
  }
  law.set_kind(kind == "rotation"      ? hil::v1::MOTION_KIND_ROTATION
               : kind == "translation" ? hil::v1::MOTION_KIND_TRANSLATION
                                       : hil::v1::MOTION_KIND_COMBINED);
  law.set_axis(parse_axis(m.choice("axis", {"x", "y", "z"})));
  const auto shape = m.choice("shape", {"one_minus_cos", "sine", "cycloidal", "minimum_jerk"}, "one_minus_cos");
  law.set_shape(shape == "sine"           ? hil::v1::MOTION_SHAPE_SINE
                : shape == "cycloidal"    ? hil::v1::MOTION_SHAPE_CYCLOIDAL
                : shape == "minimum_jerk" ? hil::v1::MOTION_SHAPE_MINIMUM_JERK
                                          : hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
  if (kind == "rotation") {
    law.set_amplitude_rad(m.number("amplitude_deg", 0, 360) * kDegToRad);
  } else if (kind == "translation") {
    law.set_amplitude_m(m.number("amplitude_m", 0, 10));
  } else {
    read_combined_translation(m, law);
  }
  law.set_frequency_hz(m.number("frequency_hz", 1e-3, 100));
  law.set_periods(static_cast<uint32_t>(m.whole_number("periods", 0, 1e6, 0.0)));
}

// motion.kind recorded: the file's samples (read here, recorded as an input so campaigns fingerprint it;
// the rig gets the samples, never the file) and the smoothing.
void read_recorded_motion(Fields& m, Scenario& s, hil::v1::MotionLaw& law) {
  const YAML::Node at = m.has("file") ? m.raw("file") : YAML::Node();
  s.recorded_file = m.file().parent_path() / m.required<std::string>("file");
  require_file(m, at, m.name("file"), s.recorded_file, s.recorded_file.string() + " does not exist");
  const double smoothing_hz = m.number("smoothing_hz", 1e-3, 1e4, hil::rig::kDefaultSmoothingHz);
  try {
    hil::rig::set_recording(hil::rig::read_recording_csv(input(s, "motion.file", s.recorded_file)), smoothing_hz, law);
  } catch (const hil::rig::RecordingError& e) {
    m.fail(at, m.name("file"), e.what());
  }
}

// motion: the law or program, its start time (every kind) and the start pose. Returns its line.
int read_motion_section(Fields& top, Scenario& s) {
  Fields m = top.child("motion");
  auto& law = *s.rig.mutable_law();
  const auto kind = m.choice("kind", {"static", "rotation", "translation", "combined", "calibration_faces",
                                      "calibration_rates", "locomotion", "recorded"});
  if (kind == "recorded") {
    read_recorded_motion(m, s, law);
  } else if (kind.starts_with("calibration_") || kind == "locomotion") {
    read_motion_program(m, kind, s.seed, law);
  } else {
    read_periodic_law(m, kind, law);
  }
  law.set_start_time_s(m.number("start_time_s", 0, 86400, 0.0));
  if (m.has("initial_pose")) {
    Fields pose = m.child("initial_pose");
    law.set_initial_roll_rad(pose.number("roll_deg", -180, 180, 0.0) * kDegToRad);
    law.set_initial_pitch_rad(pose.number("pitch_deg", -90, 90, 0.0) * kDegToRad);
    law.set_initial_yaw_rad(pose.number("yaw_deg", -180, 180, 0.0) * kDegToRad);
    law.set_initial_position_x_m(pose.number("x_m", -100, 100, 0.0));
    law.set_initial_position_y_m(pose.number("y_m", -100, 100, 0.0));
    law.set_initial_position_z_m(pose.number("z_m", -100, 100, 0.0));
    pose.finish();
  }
  m.finish();
  return m.line();
}

// The per-trial sign of oven stage i: one uniform draw from the seed's own stream for that stage.
bool ramp_goes_down(uint64_t seed, size_t stage) {
  constexpr uint64_t kOvenDirectionStreamBase = 0x4F56'454E'0000'0000ULL;  // "OVEN"
  return hil::device::Rng::for_stream(seed, kOvenDirectionStreamBase + stage).uniform() < 0.5;
}

// environment: the ambient temperature or an oven's stages (paper II.A: the table is compiled in an oven).
void read_environment_section(Fields& top, uint64_t seed, hil::v1::RigConfig& rig) {
  if (!top.has("environment")) {
    rig.set_temperature_c(25.0);
    rig.set_gravity_m_s2(kStandardGravity_m_s2);
    return;
  }
  Fields e = top.child("environment");
  rig.set_temperature_c(e.number("temperature_c", -40, 100, 25.0));
  rig.set_gravity_m_s2(e.number("gravity_m_s2", 0, 100, kStandardGravity_m_s2));
  if (e.has("oven")) {
    Fields o = e.child("oven");
    auto* oven = rig.mutable_oven();
    oven->set_initial_c(o.number("initial_c", -40, 100, rig.temperature_c()));
    const YAML::Node stages = o.has("stages") ? o.raw("stages") : YAML::Node();
    if (!stages.IsSequence() || stages.size() == 0) o.fail(stages, "environment.oven.stages", "must be a list of steps and ramps");
    for (size_t i = 0; i < stages.size(); ++i) {
      Fields st(stages[i], "environment.oven.stages[" + std::to_string(i) + "]", top.file());
      auto* stage = oven->add_stages();
      const auto kind = st.choice("kind", {"step", "ramp"});
      stage->set_step(kind == "step");
      stage->set_target_c(st.number("target_c", -40, 100));
      if (kind == "ramp") stage->set_rate_c_per_s(st.number("rate_c_per_s", 1e-6, 1.0, 0.02));
      stage->set_hold_s(st.number("hold_s", 0, 86400, 0.0));
      // direction: per_trial mirrors the ramp about the temperature it starts from in half the seeds
      // (paper II.E gives the variation's rate, not its sign).
      if (st.has("direction") && st.choice("direction", {"as_given", "per_trial"}) == "per_trial") {
        const double from_c = i == 0 ? oven->initial_c() : oven->stages(static_cast<int>(i) - 1).target_c();
        if (ramp_goes_down(seed, i)) stage->set_target_c(2 * from_c - stage->target_c());
      }
      st.finish();
    }
    o.finish();
  }
  e.finish();
}

// reconstruction: the calibration file (read now, so a bad one is a file:line:field error) and the
// interpolation.
void read_reconstruction_section(Fields& top, Scenario& s) {
  if (!top.has("reconstruction")) return;
  Fields r = top.child("reconstruction");
  if (r.has("calibration")) {
    const YAML::Node at = r.raw("calibration");
    s.calibration_file = top.file().parent_path() / r.required<std::string>("calibration");
    require_file(r, at, "reconstruction.calibration", s.calibration_file, s.calibration_file.string() + ": cannot read");
    try {
      load_calibration_file(input(s, "reconstruction.calibration", s.calibration_file));
    } catch (const std::runtime_error& e) {
      r.fail(at, "reconstruction.calibration", e.what());
    }
  }
  s.interpolation = r.choice("interpolation", {"cubic_spline", "linear", "zero_order_hold"}, "cubic_spline");
  s.displacement_candidates = r.optional<bool>("displacement_candidates", false);
  r.finish();
}

// rig: the servo (off when the section is absent). Returns its line.
int read_rig(Fields& top, Scenario& s) {
  if (!top.has("rig")) {
    read_rig_section(Fields(YAML::Load("{}"), "rig", top.file()), s.rig);
    return top.line();
  }
  Fields r = top.child("rig");
  const int line = r.line();
  read_rig_section(std::move(r), s.rig);
  return line;
}

// output: the truth's rate and the VICON reference. Returns the line to name for VICON errors.
int read_output_section(Fields& top, Scenario& s) {
  if (!top.has("output")) return top.line();
  Fields o = top.child("output");
  s.truth_rate_hz = o.number("truth_rate_hz", 1, 1e5, 1000.0);
  if (o.has("vicon")) s.vicon = read_vicon(o.child("vicon"), s.seed);
  s.record_rig_frames = o.optional<bool>("rig_frames", false);
  o.finish();
  return o.line();
}

// The checks that need more than one section: the truth and VICON grids, the rig's reach, the oven.
void check_across_sections(Fields& top, int motion_line, int rig_line, int output_line, Scenario& s) {
  const auto& file = top.file();
  const int64_t step_ns = s.profile.analog_step_ns();
  s.rig.set_sample_period_ns(step_ns);
  const double truth_period_ns = 1e9 / s.truth_rate_hz;
  const auto truth_steps = std::llround(truth_period_ns / static_cast<double>(step_ns));
  if (truth_steps < 1 || std::abs(truth_period_ns - static_cast<double>(truth_steps * step_ns)) > 0.5) {
    throw ConfigError(file, output_line, "output.truth_rate_hz",
                      "must divide the analog rate (" + std::to_string(1'000'000'000 / step_ns) + " Hz) evenly");
  }
  s.rig.set_pose_sample_period_ns(truth_steps * step_ns);
  check_rig(file, motion_line, rig_line, s);
  if (s.vicon) {
    // VICON frames fall on the truth grid: each is a truth sample, reconstructed from noisy markers.
    const int64_t pose_ns = s.rig.pose_sample_period_ns();
    const auto vicon_ns = std::llround(1e9 / s.vicon->sample_rate_hz);
    if (vicon_ns % pose_ns != 0 || s.vicon->trigger_offset_ns % pose_ns != 0) {
      throw ConfigError(file, output_line, "output.vicon",
                        "its 1000 Hz frames and trigger_offset_ms must fall on the truth grid (output.truth_rate_hz)");
    }
    try {
      hil::rig::ViconReference check(*s.vicon);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(file, output_line, "output.vicon", e.what());
    }
  }
  if (s.rig.oven().stages_size() == 0) return;
  try {
    hil::v1::Configure configure;
    *configure.mutable_rig() = s.rig;
    configure.mutable_rig()->mutable_servo()->set_enabled(false);  // the servo was checked above
    hil::rig::RigNode().configure(configure);                      // the oven's own checks (range, rates)
  } catch (const std::invalid_argument& e) {
    const int line = top.has("environment") ? top.raw("environment").Mark().line + 1 : top.line();
    throw ConfigError(file, line, "environment.oven", e.what());
  }
}

}  // namespace

uint64_t parse_seed_option(const std::string& option, const std::string& text) {
  const auto seed = decimal_u64(text);
  if (!seed) throw OptionError(option + ": " + kSeedRule + ", got '" + text + "'");
  return *seed;
}

Scenario load_scenario(const std::filesystem::path& file, const std::filesystem::path& profiles_dir,
                       std::optional<uint64_t> seed_override) {
  RunOverrides overrides;
  if (seed_override) overrides.seed = std::to_string(*seed_override);
  return load_scenario(file, profiles_dir, overrides);
}

Scenario load_scenario(const std::filesystem::path& file, const std::filesystem::path& profiles_dir,
                       const RunOverrides& overrides) {
  Fields top(parse_file(file), "", file);
  Scenario s;
  s.file = input(s, "scenario", file);
  read_run_fields(top, overrides, s);  // the seed first: the motion and VICON draw from it
  read_device_section(top, profiles_dir, s);
  read_quantum(top, overrides, s);
  const int motion_line = read_motion_section(top, s);
  read_environment_section(top, s.seed, s.rig);
  read_reconstruction_section(top, s);
  const int rig_line = read_rig(top, s);
  read_firmware_sections(top, s.firmware);
  if (s.firmware.nvm == FirmwareScenario::Nvm::file) input(s, "firmware.nvm", s.firmware.nvm_file);
  const int output_line = read_output_section(top, s);
  s.has_expectations = top.has("expect");
  if (s.has_expectations) top.raw("expect");  // read by the regression layer (harness/regression)
  read_radio_section(top, s);
  read_fault_section(top, s);
  top.finish();
  check_across_sections(top, motion_line, rig_line, output_line, s);
  return s;
}

}  // namespace hil::harness
