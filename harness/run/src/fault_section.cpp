#include "hil/run/fault_section.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>

#include "hil/device/rng.hpp"

namespace hil::harness {
namespace {

// What a kind's target must name.
enum class TargetRule { sensor_channel, any_channel, thermal_channel, adc, mcu, nvm, symbol, radio_direction, node };
// How a kind is timed: a window (permanent, transient, intermittent), a brown-out (its duration is the
// time below the threshold), a single event at start_s, or a node fault (at start_s, for good).
enum class Timing { window, brown_out, single_event, node };

// A closed or half-open range of a parameter, with its unit.
struct ValueRule {
  double lo = -std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::max();
  bool lo_open = false, integer = false;
  const char* unit = "";
};

struct KindRule {
  FaultApplier applier;
  TargetRule target;
  Timing timing = Timing::window;
  std::vector<std::string> parameters;  // the parameter fields it needs (every other one is refused)
  ValueRule value;                      // when it takes `value`
  unsigned bit_limit = 8;               // when it takes `bit`: 0 .. bit_limit - 1 (the ADC's: the profile's bits)
};

const ValueRule kAnyNumber{};
const std::vector<std::string> kParameterFields = {"value", "rate_per_s", "bit", "offset", "parameters"};

// The rules of every kind (docs/fault-injection.md, "Kinds"). A kind of hil.v1.Fault.Kind without a
// rule here is refused (and fault_section_test fails).
const std::map<std::string, KindRule>& kind_rules() {
  using A = FaultApplier;
  using T = TargetRule;
  static const std::map<std::string, KindRule> rules = {
      {"sensor_stuck_at", {A::device, T::sensor_channel, Timing::window, {"value"}, kAnyNumber}},
      {"sensor_stuck_last", {A::device, T::sensor_channel}},
      {"sensor_offset_step", {A::device, T::sensor_channel, Timing::window, {"value"}, kAnyNumber}},
      {"sensor_offset_drift", {A::device, T::sensor_channel, Timing::window, {"rate_per_s"}}},
      {"sensor_gain_change", {A::device, T::sensor_channel, Timing::window, {"value"}, {0, 1e6}}},
      {"sensor_noise_burst", {A::device, T::sensor_channel, Timing::window, {"value"}, {0, 1e9, true}}},
      {"sensor_disconnected", {A::device, T::sensor_channel}},
      {"amplifier_short_to_ground", {A::device, T::any_channel}},
      {"amplifier_short_to_supply", {A::device, T::any_channel}},
      {"amplifier_open_input", {A::device, T::any_channel}},
      {"filter_cutoff_shift", {A::device, T::any_channel, Timing::window, {"value"}, {0, 1e6, true}}},
      {"amplifier_offset_step", {A::device, T::any_channel, Timing::window, {"value"}, {-50, 50, false, false, "V"}}},
      {"adc_sar_bit_stuck_0", {A::device, T::adc, Timing::window, {"bit"}}},
      {"adc_sar_bit_stuck_1", {A::device, T::adc, Timing::window, {"bit"}}},
      {"adc_comparator_offset", {A::device, T::adc, Timing::window, {"value"}, {-50, 50, false, false, "V"}}},
      {"adc_reference_drop", {A::device, T::adc, Timing::window, {"value"}, {0, 50, true, false, "V"}}},
      {"adc_no_end_of_conversion", {A::device, T::adc}},
      {"thermal_stuck", {A::device, T::thermal_channel}},
      {"thermal_open", {A::device, T::thermal_channel}},
      {"thermal_offset", {A::device, T::thermal_channel, Timing::window, {"value"}, {-1000, 1000, false, false, "°C"}}},
      {"brown_out", {A::firmware, T::mcu, Timing::brown_out}},
      {"battery_sag", {A::firmware, T::mcu, Timing::window, {"value"}, {0, 20, true, false, "V"}}},
      {"oscillator_drift", {A::firmware, T::mcu, Timing::window, {"value"}, {-1e5, 1e5, false, false, "ppm"}}},
      {"ram_bit_flip", {A::firmware, T::symbol, Timing::single_event, {"bit", "offset"}}},
      {"nvm_bit_flip", {A::firmware, T::nvm, Timing::single_event, {"bit", "offset"}}},
      {"nvm_byte_write", {A::firmware, T::nvm, Timing::single_event, {"value", "offset"}, {0, 255, false, true}}},
      {"nvm_page_erase", {A::firmware, T::nvm, Timing::single_event}},
      {"radio_bit_errors", {A::radio, T::radio_direction, Timing::window, {"value"}, {0, 1, true}}},
      {"radio_burst_errors", {A::radio, T::radio_direction, Timing::window, {"parameters"}}},
      {"radio_fade", {A::radio, T::radio_direction}},
      {"node_crash", {A::node, T::node, Timing::node}},
      {"node_hang", {A::node, T::node, Timing::node}},
  };
  return rules;
}

// hil.v1.Fault.Kind by reflection: "KIND_SENSOR_STUCK_AT" is "sensor_stuck_at".
const std::map<std::string, hil::v1::Fault::Kind>& proto_kinds() {
  static const std::map<std::string, hil::v1::Fault::Kind> kinds = [] {
    std::map<std::string, hil::v1::Fault::Kind> out;
    const auto* e = hil::v1::Fault::Kind_descriptor();
    for (int i = 0; i < e->value_count(); ++i) {
      std::string name = e->value(i)->name();
      if (e->value(i)->number() == 0 || !name.starts_with("KIND_")) continue;
      name = name.substr(5);
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      out.emplace(name, static_cast<hil::v1::Fault::Kind>(e->value(i)->number()));
    }
    return out;
  }();
  return kinds;
}

const KindRule* rule_of(const std::string& kind) {
  const auto it = kind_rules().find(kind);
  if (it == kind_rules().end()) return nullptr;
  if (it->second.applier != FaultApplier::node && !proto_kinds().count(kind)) return nullptr;
  return &it->second;
}

std::string kind_list() {
  std::string list;
  for (const auto& k : fault_kind_names()) list += (list.empty() ? "" : ", ") + k;
  return list;
}

int64_t seconds_to_ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

std::string value_problem(double x, const ValueRule& r, const std::string& text) {
  if (!std::isfinite(x)) return "must be a finite number, got " + text;
  const bool below = r.lo_open ? !(x > r.lo) : !(x >= r.lo);
  if (below || !(x <= r.hi)) {
    const std::string unit = *r.unit ? std::string(" ") + r.unit : "";
    return "must be in " + std::string(r.lo_open ? "(" : "[") + format_number(r.lo) + ", " + format_number(r.hi) + "]" +
           unit + ", got " + text;
  }
  if (r.integer && x != std::floor(x)) return "must be a whole number, got " + text;
  return "";
}

bool is_symbol(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_' || s[0] == '.')) return false;
  for (const char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.')) return false;
  }
  return true;
}

// One entry's fields, checked by its kind's rules alone (the scenario's checks come after). `f`'s errors
// name `f`'s file, the field's line and path.
ScenarioFault read_entry(Fields& f, const YAML::Node& entry) {
  ScenarioFault out;
  out.line = f.line();
  for (auto it = entry.begin(); it != entry.end(); ++it) {
    if (it->first.Mark().line >= 0) out.field_lines[it->first.Scalar()] = it->first.Mark().line + 1;
  }
  const YAML::Node kind_at = f.has("kind") ? entry["kind"] : entry;
  out.kind = f.required<std::string>("kind");
  const KindRule* rule = rule_of(out.kind);
  if (rule == nullptr) f.fail(kind_at, f.name("kind"), "unknown fault kind '" + out.kind + "' (kinds: " + kind_list() + ")");
  auto& fault = out.fault;
  if (rule->applier != FaultApplier::node) fault.set_kind(proto_kinds().at(out.kind));

  // Fields the kind does not take are refused first: a typo'd kind must not pass with another's fields.
  auto refuse = [&](const std::string& key, const std::string& why) {
    if (f.has(key)) f.fail(entry[key], f.name(key), why);
  };
  for (const auto& p : kParameterFields) {
    if (std::find(rule->parameters.begin(), rule->parameters.end(), p) == rule->parameters.end()) {
      refuse(p, "kind " + out.kind + " takes no " + p);
    }
  }
  if (rule->timing == Timing::single_event || rule->timing == Timing::node) {
    const std::string why = rule->timing == Timing::node ? "a node fault happens once, at start_s"
                                                         : "a single event happens once, at start_s";
    for (const std::string key : {"duration_s", "period_s", "duty"}) refuse(key, "kind " + out.kind + " takes no " + key + " (" + why + ")");
  }
  if (rule->timing == Timing::brown_out) {
    for (const std::string key : {"period_s", "duty"}) refuse(key, "kind brown_out takes no " + key + " (duration_s is its time below the threshold)");
  }

  const YAML::Node target_at = f.has("target") ? entry["target"] : entry;
  const auto target = f.required<std::string>("target");
  auto one_of = [&](const std::set<std::string>& allowed) {
    if (allowed.count(target)) return;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    f.fail(target_at, f.name("target"), "kind " + out.kind + " acts on " + list + ", got '" + target + "'");
  };
  switch (rule->target) {
    case TargetRule::adc: one_of({"adc"}); break;
    case TargetRule::mcu: one_of({"mcu"}); break;
    case TargetRule::nvm: one_of({"nvm"}); break;
    case TargetRule::radio_direction: one_of({"uplink", "downlink"}); break;
    case TargetRule::node: one_of({"rig", "device", "firmware"}); break;
    case TargetRule::symbol:
      if (!is_symbol(target)) {
        f.fail(target_at, f.name("target"), "must be a firmware symbol or region (letters, digits, '_', '.'), got '" + target + "'");
      }
      break;
    default: break;  // channels: checked against the profile
  }
  fault.set_target(target);
  if (rule->applier == FaultApplier::node) out.node = target;

  fault.set_start_ns(seconds_to_ns(f.number("start_s", Range{0, 86400, "s"})));
  if (rule->timing == Timing::brown_out && !f.has("duration_s")) {
    f.fail(entry, f.name("duration_s"), "required field is missing (how long the supply stays below the MCU's threshold)");
  }
  if (f.has("duration_s")) {
    const YAML::Node at = entry["duration_s"];
    const double d = f.required<double>("duration_s");
    if (!(d > 0 && d <= 86400)) f.fail(at, f.name("duration_s"), "must be in (0, 86400] s, got " + at.Scalar());
    fault.set_duration_ns(std::max<int64_t>(1, seconds_to_ns(d)));
  }
  if (f.has("period_s") != f.has("duty")) {
    const std::string given = f.has("period_s") ? "period_s" : "duty", missing = f.has("period_s") ? "duty" : "period_s";
    f.fail(entry[given], f.name(missing), "required with " + given + " (an intermittent fault has both)");
  }
  if (f.has("period_s")) {
    const YAML::Node at = entry["period_s"];
    const double p = f.required<double>("period_s");
    if (!(p > 0 && p <= 86400)) f.fail(at, f.name("period_s"), "must be in (0, 86400] s, got " + at.Scalar());
    fault.set_period_ns(std::max<int64_t>(1, seconds_to_ns(p)));
    const YAML::Node duty_at = entry["duty"];
    const double duty = f.required<double>("duty");
    if (!(duty > 0 && duty <= 1)) f.fail(duty_at, f.name("duty"), "must be in (0, 1], got " + duty_at.Scalar());
    fault.set_duty(duty);
  }

  // With `offset: random` the bit is drawn too, unless it is given.
  const bool offset_drawn = entry["offset"] && entry["offset"].IsScalar() && entry["offset"].Scalar() == "random";
  for (const auto& p : rule->parameters) {
    if (p == "bit" && offset_drawn && !f.has(p)) continue;
    if (!f.has(p)) f.fail(entry, f.name(p), "required field is missing (kind " + out.kind + ")");
    const YAML::Node at = entry[p];
    if (p == "value" || p == "rate_per_s") {
      const double x = f.required<double>(p);
      if (const auto problem = value_problem(x, p == "value" ? rule->value : kAnyNumber, at.Scalar()); !problem.empty()) {
        f.fail(at, f.name(p), problem);
      }
      p == "value" ? fault.set_value(x) : fault.set_rate_per_s(x);
    } else if (p == "bit") {
      const double x = f.required<double>(p);
      // The ADC's limit is the profile's bit count, checked with the scenario; here a register's 32 bits.
      const ValueRule bits{0, rule->target == TargetRule::adc ? 31.0 : 7.0, false, true};
      if (const auto problem = value_problem(x, bits, at.Scalar()); !problem.empty()) f.fail(at, f.name(p), problem);
      fault.set_bit(static_cast<uint32_t>(x));
    } else if (p == "offset") {
      if (at.IsScalar() && at.Scalar() == "random") {
        f.raw(p);
        fault.set_offset(-1);
      } else {
        double x = -1;
        try {
          x = f.required<double>(p);
        } catch (const ConfigError&) {
          f.fail(at, f.name(p), "must be a byte offset (a whole number >= 0) or random, got '" + at.Scalar() + "'");
        }
        if (!(x >= 0 && x <= 9.0e15 && x == std::floor(x))) {
          f.fail(at, f.name(p), "must be a byte offset (a whole number >= 0) or random, got " + at.Scalar());
        }
        fault.set_offset(static_cast<int64_t>(x));
      }
    } else {  // parameters: Gilbert–Elliott's p_good_to_bad, p_bad_to_good, ber_bad
      const auto v = f.numbers(p, 3, "must be [p_good_to_bad, p_bad_to_good, ber_bad]");
      const ValueRule rules[3] = {{0, 1}, {0, 1, true}, {0, 1}};
      const char* names[3] = {"p_good_to_bad", "p_bad_to_good", "ber_bad"};
      for (size_t i = 0; i < 3; ++i) {
        if (const auto problem = value_problem(v[i], rules[i], format_number(v[i])); !problem.empty()) {
          f.fail(at[i], f.name(p) + "[" + std::to_string(i) + "]", std::string(names[i]) + " " + problem);
        }
        fault.add_parameters(v[i]);
      }
    }
  }
  f.finish();
  return out;
}

using Fail = std::function<void(const std::string& field, const std::string& message)>;

std::string channel_list(const hil::v1::DeviceProfile& profile, const std::function<bool(const hil::v1::AnalogChannel&)>& keep) {
  std::string list;
  for (const auto& c : profile.channels()) {
    if (keep(c)) list += (list.empty() ? "" : ", ") + c.name();
  }
  return list;
}

// The checks that need the scenario: the target channel in the profile, the start inside the run, the
// ADC's bit count and reference. `fail` throws.
void check_against_scenario(const Scenario& s, const ScenarioFault& sf, const Fail& fail) {
  const KindRule& rule = *rule_of(sf.kind);
  const auto& fault = sf.fault;
  const std::string& target = fault.target();
  auto check_channel = [&](const char* what, const std::function<bool(const hil::v1::AnalogChannel&)>& keep) {
    for (const auto& c : s.profile.channels()) {
      if (c.name() == target && keep(c)) return;
    }
    fail("target", "no " + std::string(what) + " '" + target + "' in profile " + s.profile.name() + " (" +
                       channel_list(s.profile, keep) + ")");
  };
  const auto is_thermal = [](const hil::v1::AnalogChannel& c) { return c.kind() == hil::v1::CHANNEL_KIND_THERMAL; };
  switch (rule.target) {
    case TargetRule::sensor_channel:
      check_channel("accelerometer or gyroscope channel", [&](const auto& c) { return !is_thermal(c); });
      break;
    case TargetRule::any_channel: check_channel("channel", [](const auto&) { return true; }); break;
    case TargetRule::thermal_channel: check_channel("thermal channel", is_thermal); break;
    default: break;
  }
  const int64_t end_ns = seconds_to_ns(s.duration_s);
  if (fault.start_ns() >= end_ns) {
    fail("start_s", "must be inside the run (before its end at " + format_number(s.duration_s) + " s), got " +
                        format_number(static_cast<double>(fault.start_ns()) * 1e-9));
  }
  if (rule.target == TargetRule::adc && std::count(rule.parameters.begin(), rule.parameters.end(), "bit") &&
      fault.bit() >= s.profile.adc_bits()) {
    fail("bit", "must be in [0, " + std::to_string(s.profile.adc_bits() - 1) + "] (the ADC's " +
                    std::to_string(s.profile.adc_bits()) + " bits), got " + std::to_string(fault.bit()));
  }
  if (sf.kind == "battery_sag" && !(s.firmware.battery_v > 0)) {
    fail("kind", "battery_sag needs a measured battery, and this scenario's firmware.battery_v is 0 (not measured)");
  }
  if (sf.kind == "adc_reference_drop" && !(fault.value() < s.profile.adc_reference_v())) {
    fail("value", "must be below the ADC's reference (" + format_number(s.profile.adc_reference_v()) + " V), got " +
                      format_number(fault.value()));
  }
}

// Numbers the fault as the scenario's next and derives its stream.
void number(Scenario& s, ScenarioFault& f) {
  f.fault.set_id(static_cast<uint32_t>(s.faults.size()));
  f.fault.set_draw_seed(fault_draw_seed(s.seed, f.fault.id()));
  s.faults.push_back(f);
}

// A time in ns as exact decimal seconds: 1300000000 is "1.3".
std::string seconds_text(int64_t ns) {
  std::string text = std::to_string(ns / 1'000'000'000);
  const int64_t frac = ns % 1'000'000'000;
  if (frac == 0) return text;
  char digits[16];
  std::snprintf(digits, sizeof digits, "%09lld", static_cast<long long>(frac));
  std::string f = digits;
  while (f.back() == '0') f.pop_back();
  return text + "." + f;
}

std::string exact_number(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", x);
  // The shortest text that reads back to the same double.
  for (int precision = 1; precision < 17; ++precision) {
    char shorter[40];
    std::snprintf(shorter, sizeof shorter, "%.*g", precision, x);
    if (std::strtod(shorter, nullptr) == x) return shorter;
  }
  return text;
}

}  // namespace

uint64_t fault_draw_seed(uint64_t run_seed, uint32_t id) {
  return hil::device::Rng::for_stream(run_seed, kFaultDrawStreams + id).next();
}

std::vector<std::string> fault_kind_names() {
  // In the proto's order, then the node faults.
  std::vector<std::pair<int, std::string>> ordered;
  for (const auto& [name, kind] : proto_kinds()) ordered.emplace_back(static_cast<int>(kind), name);
  std::sort(ordered.begin(), ordered.end());
  std::vector<std::string> names;
  for (const auto& [number, name] : ordered) names.push_back(name);
  names.push_back("node_crash");
  names.push_back("node_hang");
  return names;
}

std::vector<std::string> fault_parameter_fields(const std::string& kind) {
  const KindRule* rule = rule_of(kind);
  std::vector<std::string> out;
  if (rule == nullptr) return out;
  for (const auto& p : kParameterFields) {
    if (std::count(rule->parameters.begin(), rule->parameters.end(), p)) out.push_back(p);
  }
  return out;
}

FaultApplier fault_applier(const ScenarioFault& fault) {
  const KindRule* rule = rule_of(fault.kind);
  if (rule == nullptr) throw std::invalid_argument("fault kind '" + fault.kind + "': unknown");
  return rule->applier;
}

void read_fault_section(Fields& top, Scenario& s) {
  if (!top.has("faults")) return;
  const YAML::Node list = top.raw("faults");
  if (!list.IsSequence()) top.fail(list, "faults", "must be a list of {kind, target, start_s, ...} (docs/fault-injection.md)");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = "faults[" + std::to_string(i) + "]";
    Fields f(list[i], path, top.file());
    ScenarioFault fault = read_entry(f, list[i]);
    check_against_scenario(s, fault, [&](const std::string& field, const std::string& message) {
      const auto line = fault.field_lines.find(field);
      throw ConfigError(top.file(), line != fault.field_lines.end() ? line->second : fault.line, path + "." + field, message);
    });
    number(s, fault);
  }
}

ScenarioFault parse_fault_option(const std::string& text) {
  const std::string option = "--fault '" + text + "'";
  YAML::Node entry(YAML::NodeType::Map);
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t comma = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, comma - begin);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw OptionError(option + ": expected KEY=VALUE items separated by commas "
                        "(kind=sensor_stuck_at,target=gyro_y,start_s=1.3,value=1.5), got '" + item + "'");
    }
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (static_cast<const YAML::Node&>(entry)[key]) throw OptionError(option + ": " + key + ": given twice");
    if (key == "parameters") {
      YAML::Node values(YAML::NodeType::Sequence);
      size_t b = 0;
      while (b <= value.size()) {
        const size_t semi = std::min(value.find(';', b), value.size());
        values.push_back(value.substr(b, semi - b));
        b = semi + 1;
      }
      entry[key] = values;
    } else {
      entry[key] = value;
    }
    begin = comma + 1;
  }
  try {
    Fields f(entry, "", "--fault");
    return read_entry(f, entry);
  } catch (const ConfigError& e) {
    // "--fault:0: value: must be ..." as the option's message.
    const std::string what = e.what(), prefix = "--fault:" + std::to_string(e.line()) + ": ";
    throw OptionError(option + ": " + (what.starts_with(prefix) ? what.substr(prefix.size()) : what));
  }
}

std::string fault_option_text(const ScenarioFault& sf) {
  const auto& f = sf.fault;
  std::string text = "kind=" + sf.kind + ",target=" + f.target() + ",start_s=" + seconds_text(f.start_ns());
  if (f.duration_ns() > 0) text += ",duration_s=" + seconds_text(f.duration_ns());
  if (f.period_ns() > 0) text += ",period_s=" + seconds_text(f.period_ns()) + ",duty=" + exact_number(f.duty());
  for (const auto& p : fault_parameter_fields(sf.kind)) {
    if (p == "value") text += ",value=" + exact_number(f.value());
    if (p == "rate_per_s") text += ",rate_per_s=" + exact_number(f.rate_per_s());
    if (p == "bit" && f.has_bit()) text += ",bit=" + std::to_string(f.bit());
    if (p == "offset") text += ",offset=" + (f.offset() < 0 ? std::string("random") : std::to_string(f.offset()));
    if (p == "parameters") {
      text += ",parameters=";
      for (int i = 0; i < f.parameters_size(); ++i) text += (i ? ";" : "") + exact_number(f.parameters(i));
    }
  }
  return text;
}

void add_faults(Scenario& s, const std::vector<ScenarioFault>& faults) {
  for (ScenarioFault fault : faults) {
    if (rule_of(fault.kind) == nullptr) throw OptionError("--fault: unknown fault kind '" + fault.kind + "'");
    check_against_scenario(s, fault, [&](const std::string& field, const std::string& message) {
      throw OptionError("--fault '" + fault_option_text(fault) + "': " + field + ": " + message);
    });
    number(s, fault);
  }
}

}  // namespace hil::harness
