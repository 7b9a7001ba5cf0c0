#include "hil/harness/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <unistd.h>

#include "hil/device/device_node.hpp"
#include "hil/rig/motion_law.hpp"
#include "hil/rig/rig_node.hpp"

namespace hil::harness {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kStandardGravity_m_s2 = 9.80665;

// One YAML mapping being read: every key must be read exactly once, unknown keys are errors.
class Fields {
 public:
  Fields(const YAML::Node& node, std::string path, const std::filesystem::path& file)
      : node_(node), path_(std::move(path)), file_(file) {
    if (!node_.IsMap()) fail(node_, path_.empty() ? "(top level)" : path_, "must be a mapping of fields");
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field, const std::string& message) const {
    throw ConfigError(file_, at.Mark().line >= 0 ? at.Mark().line + 1 : line(), field, message);
  }
  int line() const { return node_.Mark().line + 1; }
  std::string name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }

  YAML::Node raw(const std::string& key) {
    read_.insert(key);
    return node_[key];
  }

  template <typename T>
  T required(const std::string& key) {
    if (!has(key)) throw ConfigError(file_, line(), name(key), "required field is missing");
    return convert<T>(raw(key), key);
  }

  template <typename T>
  T optional(const std::string& key, T fallback) {
    return has(key) ? convert<T>(raw(key), key) : fallback;
  }

  // A number that must satisfy lo <= x <= hi.
  double number(const std::string& key, double lo, double hi, std::optional<double> fallback = std::nullopt) {
    if (!has(key) && fallback) return *fallback;
    const YAML::Node at = node_[key];
    const double x = required<double>(key);
    if (!std::isfinite(x) || x < lo || x > hi) {
      fail(at, name(key), "must be in [" + format(lo) + ", " + format(hi) + "], got " + at.Scalar());
    }
    return x;
  }

  std::string choice(const std::string& key, const std::set<std::string>& allowed,
                     std::optional<std::string> fallback = std::nullopt) {
    if (!has(key) && fallback) return *fallback;
    const YAML::Node at = node_[key];
    const auto value = required<std::string>(key);
    if (!allowed.count(value)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(at, name(key), "must be one of " + list + ", got '" + value + "'");
    }
    return value;
  }

  Fields child(const std::string& key) {
    if (!has(key)) throw ConfigError(file_, line(), name(key), "required section is missing");
    return Fields(raw(key), name(key), file_);
  }

  // Rejects keys that were never read: a typo must not be silently ignored.
  void finish() const {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const auto key = it->first.as<std::string>();
      if (!read_.count(key)) fail(it->first, name(key), "unknown field");
    }
  }

  const std::filesystem::path& file() const { return file_; }

 private:
  template <typename T>
  T convert(const YAML::Node& value, const std::string& key) {
    try {
      return value.as<T>();
    } catch (const YAML::Exception&) {
      fail(value, name(key), std::is_same_v<T, std::string> ? "must be a text" : "must be a number, got '" + value.Scalar() + "'");
    }
  }
  static std::string format(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }

  YAML::Node node_;
  std::string path_;
  std::filesystem::path file_;
  std::set<std::string> read_;
};

YAML::Node parse_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file, 0, "(file)", "cannot be read");
  try {
    return YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file, e.mark.line + 1, "(syntax)", e.msg);
  }
}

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
      const YAML::Node at = f.raw("position_mm");
      if (!at.IsSequence() || at.size() != 3) f.fail(at, f.name("position_mm"), "must be [x, y, z] in mm");
      for (size_t i = 0; i < 3; ++i) c.add_position_m(at[i].as<double>() * 1e-3);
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
    const YAML::Node range = f.raw("range_c");
    if (!range || !range.IsSequence() || range.size() != 2) f.fail(range ? range : YAML::Node(), f.name("range_c"), "must be [min, max] in °C");
    c.set_range_min_unit(range[0].as<double>());
    c.set_range_max_unit(range[1].as<double>());
    if (!(c.range_min_unit() < c.range_max_unit())) f.fail(range, f.name("range_c"), "min must be below max");
    c.set_noise_rms_unit(f.number("noise_rms_k", 0, 1e3));
    c.set_offset_range_unit(f.number("offset_range_k", 0, 100, 0.0));
  }
  f.finish();
}

// The `firmware:` section and the `commands:` list (docs/scenarios.md, "Firmware"), apart from the rest
// of the scenario so that the rig's and the firmware's parts of the file stay separate.
void read_firmware_sections(Fields& top, FirmwareScenario& fw) {
  const std::filesystem::path& file = top.file();
  if (top.has("firmware")) {
    Fields f = top.child("firmware");
    if (f.has("nvm")) {
      const YAML::Node at = f.raw("nvm");
      const auto nvm = at.as<std::string>();
      if (nvm == "profile") {
        fw.nvm = FirmwareScenario::Nvm::profile;
      } else if (nvm == "corrupt") {
        fw.nvm = FirmwareScenario::Nvm::corrupt;
      } else if (nvm == "missing") {
        fw.nvm = FirmwareScenario::Nvm::missing;
      } else {
        fw.nvm = FirmwareScenario::Nvm::file;
        fw.nvm_file = file.parent_path() / nvm;
        if (!std::filesystem::is_regular_file(fw.nvm_file)) {
          f.fail(at, "firmware.nvm", "must be profile, corrupt, missing or an image file; no file " + fw.nvm_file.string());
        }
      }
    }
    fw.thermal_zeroing = f.optional<bool>("thermal_zeroing", false);
    fw.battery_v = f.number("battery_v", 0, 20, 0.0);
    f.finish();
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
    command.command = c.choice("command", {"start", "stop", "set_rate", "set_scan_period_us", "read_nvm", "write_nvm",
                                           "reset", "watchdog_test", "raw"});
    auto u16 = [](std::vector<std::uint8_t>& out, unsigned v) {
      out.push_back(static_cast<std::uint8_t>(v & 0xFF));
      out.push_back(static_cast<std::uint8_t>(v >> 8));
    };
    auto bytes_of = [&](const std::string& key, size_t max) {
      const YAML::Node at = c.raw(key);
      if (!at || !at.IsSequence() || at.size() == 0 || at.size() > max) {
        c.fail(at ? at : list[i], path + "." + key, "must be a list of 1.." + std::to_string(max) + " bytes");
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

Scenario load_scenario(const std::filesystem::path& file, const std::filesystem::path& profiles_dir) {
  Fields top(parse_file(file), "", file);
  Scenario s;
  s.file = file;
  s.name = top.required<std::string>("name");
  s.duration_s = top.number("duration_s", 1e-3, 86400);
  const YAML::Node seed = top.raw("seed");
  if (!seed) throw ConfigError(file, top.line(), "seed", "required field is missing");
  try {
    s.seed = seed.as<uint64_t>();
  } catch (const YAML::Exception&) {
    top.fail(seed, "seed", "must be a non-negative integer, got '" + seed.Scalar() + "'");
  }
  const double quantum_ms = top.number("quantum_ms", 0.1, 1000, 250.0);
  s.quantum_ns = static_cast<int64_t>(std::llround(quantum_ms * 1e6));

  {
    Fields device = top.child("device");
    const YAML::Node at = device.has("profile") ? device.raw("profile") : YAML::Node();
    const auto profile = device.required<std::string>("profile");
    const bool is_path = profile.find('/') != std::string::npos || profile.ends_with(".yaml");
    s.profile_file = is_path ? file.parent_path() / profile : profiles_dir / (profile + ".yaml");
    if (!std::filesystem::exists(s.profile_file)) {
      device.fail(at, "device.profile", "no profile '" + profile + "' (looked for " + s.profile_file.string() + ")");
    }
    device.finish();
    s.profile = load_profile(s.profile_file);
  }
  if (s.quantum_ns % s.profile.analog_step_ns() != 0) {
    throw ConfigError(file, top.line(), "quantum_ms", "must be a multiple of the profile's analog step (" +
                                                          std::to_string(s.profile.analog_step_ns()) + " ns)");
  }

  auto* law = s.rig.mutable_law();
  {
    Fields m = top.child("motion");
    const auto kind = m.choice("kind", {"static", "rotation", "translation"});
    if (kind == "static") {
      law->set_kind(hil::v1::MOTION_KIND_STATIC);
    } else {
      law->set_kind(kind == "rotation" ? hil::v1::MOTION_KIND_ROTATION : hil::v1::MOTION_KIND_TRANSLATION);
      law->set_axis(parse_axis(m.choice("axis", {"x", "y", "z"})));
      const auto shape = m.choice("shape", {"one_minus_cos", "sine", "cycloidal", "minimum_jerk"}, "one_minus_cos");
      law->set_shape(shape == "sine"        ? hil::v1::MOTION_SHAPE_SINE
                     : shape == "cycloidal" ? hil::v1::MOTION_SHAPE_CYCLOIDAL
                     : shape == "minimum_jerk" ? hil::v1::MOTION_SHAPE_MINIMUM_JERK
                                               : hil::v1::MOTION_SHAPE_ONE_MINUS_COS);
      if (kind == "rotation") {
        law->set_amplitude_rad(m.number("amplitude_deg", 0, 360) * kDegToRad);
      } else {
        law->set_amplitude_m(m.number("amplitude_m", 0, 10));
      }
      law->set_frequency_hz(m.number("frequency_hz", 1e-3, 100));
      law->set_periods(static_cast<uint32_t>(m.number("periods", 0, 1e6, 0.0)));
      law->set_start_time_s(m.number("start_time_s", 0, 86400, 0.0));
    }
    if (m.has("initial_pose")) {
      Fields pose = m.child("initial_pose");
      law->set_initial_roll_rad(pose.number("roll_deg", -180, 180, 0.0) * kDegToRad);
      law->set_initial_pitch_rad(pose.number("pitch_deg", -90, 90, 0.0) * kDegToRad);
      law->set_initial_yaw_rad(pose.number("yaw_deg", -180, 180, 0.0) * kDegToRad);
      law->set_initial_position_x_m(pose.number("x_m", -100, 100, 0.0));
      law->set_initial_position_y_m(pose.number("y_m", -100, 100, 0.0));
      law->set_initial_position_z_m(pose.number("z_m", -100, 100, 0.0));
      pose.finish();
    }
    m.finish();
  }
  if (top.has("environment")) {
    Fields e = top.child("environment");
    s.rig.set_temperature_c(e.number("temperature_c", -40, 100, 25.0));
    s.rig.set_gravity_m_s2(e.number("gravity_m_s2", 0, 100, kStandardGravity_m_s2));
    if (e.has("oven")) {
      // An oven profile (paper II.A: the tuning table is compiled in a controlled oven).
      Fields o = e.child("oven");
      auto* oven = s.rig.mutable_oven();
      oven->set_initial_c(o.number("initial_c", -40, 100, s.rig.temperature_c()));
      const YAML::Node stages = o.raw("stages");
      if (!stages || !stages.IsSequence() || stages.size() == 0) {
        o.fail(stages ? stages : YAML::Node(), "environment.oven.stages", "must be a list of steps and ramps");
      }
      for (size_t i = 0; i < stages.size(); ++i) {
        Fields st(stages[i], "environment.oven.stages[" + std::to_string(i) + "]", file);
        auto* stage = oven->add_stages();
        const auto kind = st.choice("kind", {"step", "ramp"});
        stage->set_step(kind == "step");
        stage->set_target_c(st.number("target_c", -40, 100));
        if (kind == "ramp") stage->set_rate_c_per_s(st.number("rate_c_per_s", 1e-6, 1.0, 0.02));
        stage->set_hold_s(st.number("hold_s", 0, 86400, 0.0));
        st.finish();
      }
      o.finish();
    }
    e.finish();
  } else {
    s.rig.set_temperature_c(25.0);
    s.rig.set_gravity_m_s2(kStandardGravity_m_s2);
  }
  read_firmware_sections(top, s.firmware);
  if (top.has("output")) {
    Fields o = top.child("output");
    s.truth_rate_hz = o.number("truth_rate_hz", 1, 1e5, 1000.0);
    o.finish();
  }
  top.finish();
  s.rig.set_sample_period_ns(s.profile.analog_step_ns());
  const double truth_period_ns = 1e9 / s.truth_rate_hz;
  const auto truth_steps = std::llround(truth_period_ns / static_cast<double>(s.profile.analog_step_ns()));
  if (truth_steps < 1 || std::abs(truth_period_ns - static_cast<double>(truth_steps * s.profile.analog_step_ns())) > 0.5) {
    throw ConfigError(file, top.line(), "output.truth_rate_hz",
                      "must divide the analog rate (" + std::to_string(1'000'000'000 / s.profile.analog_step_ns()) +
                          " Hz) evenly");
  }
  s.rig.set_pose_sample_period_ns(truth_steps * s.profile.analog_step_ns());
  try {
    hil::rig::MotionLawModel check(s.rig.law(), s.rig.gravity_m_s2());
    if (s.rig.oven().stages_size() > 0) {
      hil::v1::Configure configure;
      *configure.mutable_rig() = s.rig;
      hil::rig::RigNode().configure(configure);  // the oven's own checks (range, rates)
    }
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, top.line(), s.rig.oven().stages_size() > 0 ? "environment.oven" : "motion", e.what());
  }
  return s;
}

}  // namespace hil::harness
