#include "hil/campaign/fault_space.hpp"

#include <charconv>
#include <cmath>
#include <map>

#include "hil/device/rng.hpp"
#include "hil/run/fault_section.hpp"
#include "hil/run/yaml_fields.hpp"

namespace hil::harness {
namespace {

// The fields a fault campaign may choose, in the order of a fault's text.
const std::vector<std::string> kChoosable = {"target", "start_s", "duration_s", "period_s", "duty",
                                             "value",  "rate_per_s", "bit", "offset", "parameters"};
constexpr double kMaxCombinations = 1e6;

std::string shortest(double x) {
  char buffer[64];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, x).ptr;
  return std::string(buffer, end);
}

std::string integer_text(double x) { return std::to_string(static_cast<int64_t>(x)); }

// [lo, hi] of a distribution's mapping ({uniform: [lo, hi]}).
std::pair<double, double> bounds(Fields& e, const YAML::Node& at, const std::string& field, const std::string& form) {
  const YAML::Node pair = at[form];
  const std::string shape = "{" + form + ": [lo, hi]} needs two numbers lo <= hi";
  if (!pair.IsSequence() || pair.size() != 2) e.fail(at, e.name(field), shape);
  double lo = 0, hi = 0;
  try {
    lo = pair[0].as<double>();
    hi = pair[1].as<double>();
  } catch (const YAML::Exception&) {
    e.fail(pair, e.name(field), shape);
  }
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) e.fail(pair, e.name(field), shape + ", got [" + pair[0].Scalar() + ", " + pair[1].Scalar() + "]");
  if (form == "log_uniform" && lo <= 0) e.fail(pair, e.name(field), "{log_uniform: [lo, hi]} needs 0 < lo <= hi");
  if (form == "range" && (lo != std::floor(lo) || hi != std::floor(hi))) {
    e.fail(pair, e.name(field), "{range: [lo, hi]} needs whole numbers (both included)");
  }
  return {lo, hi};
}

// A kind's several parameters, as --fault writes them: "a;b;c".
std::string parameter_list(Fields& e, const YAML::Node& at, const std::string& field) {
  std::string text;
  for (size_t i = 0; i < at.size(); ++i) {
    if (!at[i].IsScalar()) e.fail(at[i], e.name(field), "must be a list of numbers, or a list of such lists to choose from");
    text += (i ? ";" : "") + at[i].Scalar();
  }
  return text;
}

FieldChoice read_choice(Fields& e, const std::string& field, bool exhaustive) {
  const YAML::Node at = e.raw(field);
  FieldChoice c;
  c.field = field;
  c.line = at.Mark().line + 1;
  if (field == "parameters") {
    // [a, b, c]: fixed; [[a, b, c], [d, e, f]]: one of them.
    if (!at.IsSequence() || at.size() == 0) e.fail(at, e.name(field), "must be a list of numbers, or a list of such lists to choose from");
    if (at[0].IsSequence()) {
      for (size_t i = 0; i < at.size(); ++i) c.values.push_back(parameter_list(e, at[i], field));
      c.form = FieldChoice::Form::list;
    } else {
      c.values = {parameter_list(e, at, field)};
    }
    return c;
  }
  if (at.IsScalar()) {
    c.values = {at.Scalar()};
    return c;
  }
  if (at.IsSequence()) {
    if (at.size() == 0) e.fail(at, e.name(field), "an empty list: nothing to choose from");
    for (size_t i = 0; i < at.size(); ++i) {
      if (!at[i].IsScalar()) e.fail(at[i], e.name(field) + "[" + std::to_string(i) + "]", "must be a value");
      c.values.push_back(at[i].Scalar());
    }
    c.form = FieldChoice::Form::list;
    return c;
  }
  if (at.IsMap() && at.size() == 1) {
    const std::string form = at.begin()->first.as<std::string>();
    if (form == "uniform" || form == "log_uniform" || form == "range") {
      if (exhaustive && form != "range") {
        e.fail(at, e.name(field), "an exhaustive list takes values, lists and {range: [lo, hi]}, not {" + form + ": ...}");
      }
      std::tie(c.lo, c.hi) = bounds(e, at, field, form);
      c.form = form == "uniform" ? FieldChoice::Form::uniform
               : form == "log_uniform" ? FieldChoice::Form::log_uniform
                                       : FieldChoice::Form::range;
      return c;
    }
  }
  e.fail(at, e.name(field), "must be a value, a list of values, or {uniform | log_uniform | range: [lo, hi]}");
}

// The values a choice can take that the spec's check tries: every listed one, a range's ends.
std::vector<std::string> corner_values(const FieldChoice& c) {
  switch (c.form) {
    case FieldChoice::Form::fixed:
    case FieldChoice::Form::list: return c.values;
    case FieldChoice::Form::range: return {integer_text(c.lo), integer_text(c.hi)};
    default: return {shortest(c.lo), shortest(c.hi)};
  }
}

std::string fault_text(const std::string& kind, const std::vector<std::pair<std::string, std::string>>& fields) {
  std::string text = "kind=" + kind;
  for (const auto& [k, v] : fields) text += "," + k + "=" + v;
  return text;
}

// Checks one possible fault against the row's scenario. A refusal names the field that was varied, or,
// with no field varied (`entry` given), the entry's field that the refusal names ("target: ..."), at its
// line; the fault's text is said once, not again in the option's own words.
void check_fault(Fields& e, const YAML::Node& at, const std::string& field, const Scenario& scenario, const std::string& text,
                 const YAML::Node* entry = nullptr) {
  try {
    Scenario copy = scenario;
    add_fault_text(copy, text);
  } catch (const std::exception& ex) {
    const std::string what = ex.what(), option = "--fault '" + text + "': ";
    const std::string why = what.starts_with(option) ? what.substr(option.size()) : what;
    const std::string named = why.substr(0, why.find(": "));
    if (entry != nullptr && named != why && named.find_first_of(" ,'") == std::string::npos && (*entry)[named]) {
      e.fail((*entry)[named], e.name(named), "the fault " + text + " is refused: " + why);
    }
    e.fail(at, field, "the fault " + text + " is refused: " + why);
  }
}

FaultSpaceEntry read_entry(Fields& e, const YAML::Node& node, bool exhaustive) {
  FaultSpaceEntry entry;
  entry.line = e.line();
  entry.kind = e.required<std::string>("kind");
  if (!exhaustive) entry.weight = e.has("weight") ? e.number("weight", 1e-9, 1e9) : 1.0;
  for (const auto& field : kChoosable) {
    if (e.has(field)) entry.fields.push_back(read_choice(e, field, exhaustive));
  }
  e.finish();
  (void)node;
  return entry;
}

// Every combination of the entry's values, in order (the last field varies fastest).
void add_combinations(const FaultSpaceEntry& entry, std::vector<std::string>& out, Fields& e, const YAML::Node& at) {
  std::vector<std::vector<std::string>> values;
  double count = 1;
  for (const auto& c : entry.fields) {
    std::vector<std::string> v = c.values;
    if (c.form == FieldChoice::Form::range) {
      v.clear();
      for (double x = c.lo; x <= c.hi && v.size() <= kMaxCombinations; x += 1) v.push_back(integer_text(x));
    }
    values.push_back(std::move(v));
    count *= static_cast<double>(values.back().size());
  }
  if (count + static_cast<double>(out.size()) > kMaxCombinations) {
    e.fail(at, e.name("kind"), "more than " + shortest(kMaxCombinations) + " combinations");
  }
  std::vector<size_t> index(values.size(), 0);
  while (true) {
    std::vector<std::pair<std::string, std::string>> fields;
    for (size_t i = 0; i < values.size(); ++i) fields.push_back({entry.fields[i].field, values[i][index[i]]});
    out.push_back(fault_text(entry.kind, fields));
    size_t i = values.size();
    while (i > 0 && ++index[i - 1] == values[i - 1].size()) index[--i] = 0;
    if (i == 0) break;
  }
}

}  // namespace

void add_fault_text(Scenario& scenario, const std::string& text) {
  add_faults(scenario, {parse_fault_option(text)});
}

FaultSpace read_fault_space(Fields& top, const Scenario& scenario) {
  Fields f = top.child("faults");
  FaultSpace space;
  const double seeds = f.number("seeds", 1, 1e6, 1.0);
  if (seeds != std::floor(seeds)) f.fail(f.raw("seeds"), f.name("seeds"), "must be a whole number");
  space.seeds = static_cast<uint32_t>(seeds);
  if (f.has("draw") == f.has("exhaustive")) {
    f.fail(f.raw("draw"), f.name("draw"), "give either draw: (kinds drawn per trial) or exhaustive: (every combination)");
  }
  space.exhaustive = f.has("exhaustive");
  const std::string list_key = space.exhaustive ? "exhaustive" : "draw";
  const YAML::Node list = f.raw(list_key);
  if (!list.IsSequence() || list.size() == 0) f.fail(list, f.name(list_key), "must be a list of faults (kind, target, ...)");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node item = list[i];
    Fields e(item, f.name(list_key) + "[" + std::to_string(i) + "]", f.file());
    FaultSpaceEntry entry = read_entry(e, item, space.exhaustive);
    if (space.exhaustive) {
      const size_t first = space.combinations.size();
      add_combinations(entry, space.combinations, e, item);
      for (size_t k = first; k < space.combinations.size(); ++k) {
        check_fault(e, item, e.name("kind"), scenario, space.combinations[k], &item);
      }
    } else {
      // Every value a field can take that decides validity (each listed one, a range's ends), one field
      // at a time with the others at their first.
      std::vector<std::pair<std::string, std::string>> base;
      for (const auto& c : entry.fields) base.push_back({c.field, corner_values(c).front()});
      check_fault(e, item, e.name("kind"), scenario, fault_text(entry.kind, base), &item);
      for (size_t k = 0; k < entry.fields.size(); ++k) {
        for (const auto& v : corner_values(entry.fields[k])) {
          auto fields = base;
          fields[k].second = v;
          const YAML::Node at = item[entry.fields[k].field];
          check_fault(e, at, e.name(entry.fields[k].field), scenario, fault_text(entry.kind, fields));
        }
      }
    }
    space.entries.push_back(std::move(entry));
  }
  f.finish();
  return space;
}

uint64_t fault_draw_stream(uint64_t trial_index) { return 0x4644524157000000ULL + trial_index; }  // "FDRAW"

std::string trial_fault_text(const FaultSpace& space, uint64_t campaign_seed, uint64_t trial_index, uint64_t trial_in_row) {
  std::string text;
  if (space.exhaustive) {
    text = space.combinations.at((trial_in_row / space.seeds) % space.combinations.size());
  } else {
    auto rng = hil::device::Rng::for_stream(campaign_seed, fault_draw_stream(trial_index));
    double total = 0;
    for (const auto& e : space.entries) total += e.weight;
    double pick = rng.uniform() * total;
    const FaultSpaceEntry* entry = &space.entries.back();
    for (const auto& e : space.entries) {
      if (pick < e.weight) {
        entry = &e;
        break;
      }
      pick -= e.weight;
    }
    std::vector<std::pair<std::string, std::string>> fields;
    for (const auto& c : entry->fields) {
      const double u = rng.uniform();
      std::string v;
      switch (c.form) {
        case FieldChoice::Form::fixed: v = c.values.front(); break;
        case FieldChoice::Form::list: v = c.values[std::min(c.values.size() - 1, static_cast<size_t>(u * c.values.size()))]; break;
        case FieldChoice::Form::uniform: v = shortest(c.lo + u * (c.hi - c.lo)); break;
        case FieldChoice::Form::log_uniform: {
          const double a = hil::device::portable_log(c.lo), b = hil::device::portable_log(c.hi);
          v = shortest(std::min(c.hi, std::max(c.lo, hil::device::portable_exp(a + u * (b - a)))));
          break;
        }
        case FieldChoice::Form::range: v = integer_text(std::min(c.hi, c.lo + std::floor(u * (c.hi - c.lo + 1)))); break;
      }
      fields.push_back({c.field, v});
    }
    text = fault_text(entry->kind, fields);
  }
  return fault_option_text(parse_fault_option(text));
}

}  // namespace hil::harness
