#include "hil/regression/expectations.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "hil/radio/receiver.hpp"
#include "hil/report/statistics.hpp"
#include "hil/run/summary_schema.hpp"
#include "hil/run/yaml_fields.hpp"

namespace hil::harness {
namespace {

const std::set<std::string> kStatistics = {"mean", "min", "max", "rms_error", "max_error"};

std::string number_text(double x) {
  std::ostringstream s;
  s << std::setprecision(6) << x;
  return s.str();
}

std::string value_text(const nlohmann::json& v) {
  if (v.is_number_float()) return number_text(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// ---- Reading ----

std::vector<std::string> text_list(Fields& f, const std::string& key) {
  const YAML::Node at = f.raw(key);
  std::vector<std::string> out;
  if (at.IsScalar()) {
    out.push_back(at.Scalar());
  } else if (at.IsSequence()) {
    for (const auto& item : at) {
      if (!item.IsScalar()) f.fail(item, f.name(key), "must be a list of texts");
      out.push_back(item.Scalar());
    }
  } else {
    f.fail(at, f.name(key), "must be a list of texts");
  }
  if (out.empty()) f.fail(at, f.name(key), "must name at least one value");
  return out;
}

// A bound mapping `{max: 0}`, `{min: 1, max: 2}`, `{equals: ok}`, `{excludes: [stuck]}`, checked against
// the type of the value it bounds.
Bound read_bound(const YAML::Node& node, const std::string& field, const std::filesystem::path& file, SummaryValue value) {
  Fields f(node, field, file);
  Bound b;
  const bool numeric = value == SummaryValue::number, is_list = value == SummaryValue::list;
  for (const char* key : {"max", "min"}) {
    if (!f.has(key)) continue;
    if (!numeric) f.fail(node[key], f.name(key), "applies to numbers only; this value is not a number");
    (std::string(key) == "max" ? b.max : b.min) = f.required<double>(key);
  }
  if (f.has("equals")) {
    const YAML::Node at = f.raw("equals");
    if (!at.IsScalar()) f.fail(at, f.name("equals"), "must be a number, a text or true/false");
    if (is_list) f.fail(at, f.name("equals"), "does not apply to a list; use includes or excludes");
    if (numeric) {
      b.equals = f.required<double>("equals");
    } else if (value == SummaryValue::boolean) {
      b.equals = f.required<bool>("equals");
    } else {
      b.equals = at.Scalar();
    }
  }
  for (const char* key : {"excludes", "includes"}) {
    if (!f.has(key)) continue;
    if (!is_list) f.fail(node[key], f.name(key), "applies to lists only; this value is not a list");
    (std::string(key) == "excludes" ? b.excludes : b.includes) = text_list(f, key);
  }
  f.finish();
  if (!b.max && !b.min && !b.equals && b.excludes.empty() && b.includes.empty()) {
    f.fail(node, field, "needs at least one of max, min, equals, excludes, includes");
  }
  if (b.max && b.min && *b.min > *b.max) f.fail(node, field, "min is above max: nothing can pass");
  return b;
}

std::string bound_text(const Bound& b) {
  std::vector<std::string> parts;
  if (b.min) parts.push_back(">= " + number_text(*b.min));
  if (b.max) parts.push_back("<= " + number_text(*b.max));
  if (b.equals) parts.push_back("== " + value_text(*b.equals));
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return "[" + s + "]";
  };
  if (!b.excludes.empty()) parts.push_back("excludes " + list(b.excludes));
  if (!b.includes.empty()) parts.push_back("includes " + list(b.includes));
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : " and ") + p;
  return s;
}

void read_summary_bounds(const YAML::Node& node, const std::filesystem::path& file, std::vector<Expectation>& out) {
  if (!node.IsMap()) throw ConfigError(file, node.Mark().line + 1, "expect.summary", "must be a mapping of summary.json paths to bounds");
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string path = it->first.Scalar();
    const std::string field = "expect.summary." + path;
    const SummaryPath* entry = find_summary_path(path);
    if (entry == nullptr) {
      throw ConfigError(file, it->first.Mark().line + 1, field,
                        summary_pattern_of(path).empty()
                            ? "is not a summary.json path (keys separated by dots, a list element as name[N] or name[NAME])"
                            : "summary.json has no such path (docs/scenarios.md, \"Expectations\", lists them)");
    }
    Expectation e;
    e.kind = Expectation::Kind::summary;
    e.scenario_line = it->first.Mark().line + 1;
    e.name = path;
    e.path = path;
    e.bound = read_bound(it->second, field, file, entry->value);
    out.push_back(std::move(e));
  }
}

void read_window(Fields& f, double duration_s, Expectation& e) {
  const Range range{0, duration_s, "s (the run's duration)"};
  e.from_s = f.number("from_s", range, 0.0);
  e.to_s = f.number("to_s", range, duration_s);
  if (e.to_s < e.from_s) f.fail(f.raw("to_s"), f.name("to_s"), "must not be before from_s");
}

void read_channel_bounds(const YAML::Node& list, const Scenario& s, std::vector<Expectation>& out) {
  const auto& file = s.file;
  if (!list.IsSequence()) throw ConfigError(file, list.Mark().line + 1, "expect.channels", "must be a list of {channel, from_s, to_s, STATISTIC: BOUND}");
  std::set<std::string> names;
  for (const auto& c : s.profile.channels()) names.insert(c.name());
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string field = "expect.channels[" + std::to_string(i) + "]";
    Fields f(list[i], field, file);
    Expectation base;
    base.kind = Expectation::Kind::channel;
    base.scenario_line = f.line();
    base.channel = f.choice("channel", names);
    read_window(f, s.duration_s, base);
    bool any = false;
    for (const auto& stat : kStatistics) {
      if (!f.has(stat)) continue;
      any = true;
      Expectation e = base;
      e.statistic = stat;
      e.bound = read_bound(f.raw(stat), f.name(stat), file, SummaryValue::number);
      e.name = e.channel + "." + stat + " in [" + number_text(e.from_s) + ", " + number_text(e.to_s) + "] s";
      out.push_back(std::move(e));
    }
    f.finish();
    if (!any) f.fail(list[i], field, "needs a bound on at least one of mean, min, max, rms_error, max_error");
  }
}

void read_events(const YAML::Node& list, const Scenario& s, std::vector<Expectation>& out) {
  const auto& file = s.file;
  if (!list.IsSequence()) throw ConfigError(file, list.Mark().line + 1, "expect.events", "must be a list of {reset: CAUSE, ...} or {fault_flag: NAME, ...}");
  const auto flag_names = fault_flag_names(0xFFFF);
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string field = "expect.events[" + std::to_string(i) + "]";
    Fields f(list[i], field, file);
    Expectation e;
    e.scenario_line = f.line();
    if (f.has("reset") == f.has("fault_flag")) f.fail(list[i], field, "needs exactly one of reset or fault_flag");
    if (f.has("reset")) {
      e.kind = Expectation::Kind::reset;
      e.cause = f.choice("reset", {"watchdog", "software", "brown_out", "any"});
      read_window(f, s.duration_s, e);
      e.name = (e.cause == "any" ? std::string("a") : "a " + e.cause) + " reset in [" + number_text(e.from_s) + ", " +
               number_text(e.to_s) + "] s";
    } else {
      e.kind = Expectation::Kind::fault_flag;
      e.flag = f.choice("fault_flag", std::set<std::string>(flag_names.begin(), flag_names.end()));
      e.from_s = f.number("after_s", Range{0, s.duration_s, "s (the run's duration)"});
      e.to_s = e.from_s + f.number("within_ms", Range{0, 86400e3, "ms"}) * 1e-3;
      e.name = "fault flag " + e.flag + " raised in [" + number_text(e.from_s) + ", " + number_text(e.to_s) + "] s";
    }
    f.finish();
    out.push_back(std::move(e));
  }
}

// ---- Evaluating ----

// The value at a concrete path, or nullptr. "name[N]" is element N (from 0) of a list; "name[TEXT]" the
// first element whose "name" (or, in commands.list, "command") is TEXT.
const nlohmann::json* resolve(const nlohmann::json& summary, const std::string& path) {
  const nlohmann::json* at = &summary;
  std::istringstream parts(path);
  for (std::string part; std::getline(parts, part, '.');) {
    const auto open = part.find('[');
    const std::string key = part.substr(0, open);
    if (!at->is_object() || !at->contains(key)) return nullptr;
    at = &(*at)[key];
    if (open == std::string::npos) continue;
    const std::string selector = part.substr(open + 1, part.size() - open - 2);
    if (!at->is_array()) return nullptr;
    const nlohmann::json* found = nullptr;
    if (selector.find_first_not_of("0123456789") == std::string::npos) {
      const size_t index = std::stoul(selector);
      if (index < at->size()) found = &(*at)[index];
    } else {
      for (const auto& element : *at) {
        if ((element.value("name", "") == selector) || (element.value("command", "") == selector)) {
          found = &element;
          break;
        }
      }
    }
    if (found == nullptr) return nullptr;
    at = found;
  }
  return at;
}

bool holds(const Bound& b, const nlohmann::json& v) {
  if ((b.max || b.min) && !v.is_number()) return false;
  if (b.max && !(v.get<double>() <= *b.max)) return false;
  if (b.min && !(v.get<double>() >= *b.min)) return false;
  if (b.equals) {
    if (b.equals->is_number() != v.is_number()) return false;
    if (v.is_number() ? v.get<double>() != b.equals->get<double>() : v != *b.equals) return false;
  }
  if (!b.excludes.empty() || !b.includes.empty()) {
    if (!v.is_array()) return false;
    auto has = [&](const std::string& x) { return std::find(v.begin(), v.end(), nlohmann::json(x)) != v.end(); };
    for (const auto& x : b.excludes) {
      if (has(x)) return false;
    }
    for (const auto& x : b.includes) {
      if (!has(x)) return false;
    }
  }
  return true;
}

// The channel's statistic over its window, as the summary's "channels" computes it over the whole run:
// the decoded values, and their error against the truth delayed by the filter lag, interpolated linearly.
std::optional<double> window_statistic(const Expectation& e, const Receiver& receiver) {
  const auto channel = receiver.channel_index(e.channel);
  if (!channel) return std::nullopt;
  std::vector<double> values, errors;
  receiver.for_each_scan([&](double t_s, const double* decoded, const double* truth) {
    if (t_s < e.from_s || t_s > e.to_s) return;
    values.push_back(decoded[*channel]);
    if (truth != nullptr) errors.push_back(values.back() - truth[*channel]);
  });
  if (e.statistic == "mean" || e.statistic == "min" || e.statistic == "max") {
    if (values.empty()) return std::nullopt;
    if (e.statistic == "mean") return mean_of(values);
    return e.statistic == "min" ? *std::min_element(values.begin(), values.end()) : *std::max_element(values.begin(), values.end());
  }
  if (errors.empty()) return std::nullopt;
  if (e.statistic == "rms_error") return rms_of(errors);
  double worst = 0;
  for (double x : errors) worst = std::max(worst, std::abs(x));
  return worst;
}

std::string window_text(double from_s, double to_s) {
  return "[" + number_text(from_s) + ", " + number_text(to_s) + "] s";
}

ExpectationResult evaluate_one(const Expectation& e, const nlohmann::json& summary, const Receiver& receiver) {
  ExpectationResult r;
  r.name = e.name;
  r.scenario_line = e.scenario_line;
  switch (e.kind) {
    case Expectation::Kind::summary: {
      r.kind = "summary";
      r.expected = bound_text(e.bound);
      const nlohmann::json* v = resolve(summary, e.path);
      r.actual = v ? value_text(*v) : "absent from summary.json";
      r.passed = v && holds(e.bound, *v);
      break;
    }
    case Expectation::Kind::channel: {
      r.kind = "channel";
      r.expected = bound_text(e.bound);
      const auto value = window_statistic(e, receiver);
      r.actual = value ? number_text(*value) : "no decoded samples compared in the window";
      r.passed = value && holds(e.bound, nlohmann::json(*value));
      break;
    }
    case Expectation::Kind::reset: {
      r.kind = "event";
      r.expected = (e.cause == "any" ? std::string("a reset") : "a " + e.cause + " reset") + " in " + window_text(e.from_s, e.to_s);
      std::string seen;
      for (const auto& reset : summary.value("firmware_resets", nlohmann::json::array())) {
        const double t = reset.value("t_s", -1.0);
        const std::string cause = reset.value("cause", "");
        seen += (seen.empty() ? "" : ", ") + cause + " at " + number_text(t) + " s";
        if ((e.cause == "any" || cause == e.cause) && t >= e.from_s && t <= e.to_s) r.passed = true;
      }
      r.actual = seen.empty() ? "no reset" : seen;
      break;
    }
    case Expectation::Kind::fault_flag: {
      r.kind = "event";
      r.expected = e.flag + " raised in " + window_text(e.from_s, e.to_s);
      std::string seen;
      const auto stream = summary.value("status_stream", nlohmann::json::object());
      for (const auto& raised : stream.value("fault_flags_raised", nlohmann::json::array())) {
        if (raised.value("flag", "") != e.flag) continue;
        const double t = raised.value("t_s", -1.0);
        seen += (seen.empty() ? "raised at " : ", ") + number_text(t) + " s";
        if (t >= e.from_s && t <= e.to_s) r.passed = true;
      }
      r.actual = seen.empty() ? "never raised" : seen;
      break;
    }
  }
  return r;
}

}  // namespace

std::vector<Expectation> load_expectations(const Scenario& scenario) {
  std::vector<Expectation> out;
  if (!scenario.has_expectations) return out;
  const YAML::Node root = parse_file(scenario.file);
  Fields expect(root["expect"], "expect", scenario.file);
  if (expect.has("summary")) read_summary_bounds(expect.raw("summary"), scenario.file, out);
  if (expect.has("channels")) read_channel_bounds(expect.raw("channels"), scenario, out);
  if (expect.has("events")) read_events(expect.raw("events"), scenario, out);
  expect.finish();
  if (out.empty()) throw ConfigError(scenario.file, expect.line(), "expect", "holds no expectation (summary, channels or events)");
  return out;
}

std::vector<ExpectationResult> evaluate_expectations(const std::vector<Expectation>& expectations,
                                                     const nlohmann::json& summary, const Receiver& receiver) {
  std::vector<ExpectationResult> results;
  for (const auto& e : expectations) results.push_back(evaluate_one(e, summary, receiver));
  return results;
}

nlohmann::json expectations_json(const std::vector<ExpectationResult>& results) {
  nlohmann::json list = nlohmann::json::array();
  size_t failed = 0;
  for (const auto& r : results) {
    failed += r.passed ? 0 : 1;
    list.push_back({{"name", r.name}, {"kind", r.kind}, {"scenario_line", r.scenario_line},
                    {"expected", r.expected}, {"actual", r.actual}, {"passed", r.passed}});
  }
  return {{"passed", results.size() - failed}, {"failed", failed}, {"list", list}};
}

std::vector<ExpectationResult> expectations_from_summary(const nlohmann::json& summary) {
  std::vector<ExpectationResult> results;
  if (!summary.contains("expectations")) return results;
  for (const auto& e : summary["expectations"].value("list", nlohmann::json::array())) {
    ExpectationResult r;
    r.name = e.value("name", "");
    r.kind = e.value("kind", "");
    r.expected = e.value("expected", "");
    r.actual = e.value("actual", "");
    r.scenario_line = e.value("scenario_line", 0);
    r.passed = e.value("passed", false);
    results.push_back(std::move(r));
  }
  return results;
}

std::vector<JunitCase> expectation_cases(const std::string& scenario, const std::vector<ExpectationResult>& results) {
  std::vector<JunitCase> cases;
  for (const auto& r : results) {
    JunitCase c{scenario, r.name, std::nullopt};
    if (!r.passed) c.failure = "expected " + r.expected + ", got " + r.actual + " (scenario line " + std::to_string(r.scenario_line) + ")";
    cases.push_back(std::move(c));
  }
  return cases;
}

std::string format_expectations(const std::vector<ExpectationResult>& results) {
  if (results.empty()) return "";
  size_t failed = 0, width = 0;
  for (const auto& r : results) {
    failed += r.passed ? 0 : 1;
    width = std::max(width, r.name.size());
  }
  std::ostringstream out;
  out << "expectations: " << results.size() - failed << " passed, " << failed << " failed\n";
  for (const auto& r : results) {
    out << "  " << (r.passed ? "PASS " : "FAIL ") << std::left << std::setw(static_cast<int>(width)) << r.name
        << "  expected " << r.expected << ", actual " << r.actual << "  (line " << r.scenario_line << ")\n";
  }
  return out.str();
}

}  // namespace hil::harness
