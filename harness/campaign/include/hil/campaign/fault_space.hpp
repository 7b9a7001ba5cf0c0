// A fault campaign's fault space (docs/fault-injection.md, "Campaigns"): the faults a spec's `faults:`
// section lets its trials draw (kinds with weights, each field fixed, a list, or a uniform, log-uniform or
// integer range) or lists exhaustively (every combination of listed values), and the seeds the trials
// share, each seed's golden twin run once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hil/run/scenario.hpp"

namespace hil::harness {

class Fields;

// How one field of a fault is chosen.
struct FieldChoice {
  enum class Form { fixed, list, uniform, log_uniform, range };
  std::string field;               // target, start_s, duration_s, period_s, duty, value, rate_per_s, bit, offset
  Form form = Form::fixed;
  std::vector<std::string> values; // fixed: one; list: every element, as written
  double lo = 0, hi = 0;           // uniform, log_uniform, range (integers, both ends included)
  int line = 0;
};

struct FaultSpaceEntry {
  std::string kind;
  double weight = 1;               // draw: the entry is drawn with weight / (sum of weights)
  std::vector<FieldChoice> fields;
  int line = 0;
};

struct FaultSpace {
  uint32_t seeds = 1;              // trial j of a row runs on the row's seed number j mod seeds
  bool exhaustive = false;         // every combination of `combinations`, instead of draws from `entries`
  std::vector<FaultSpaceEntry> entries;
  std::vector<std::string> combinations;  // exhaustive: each fault as its `--fault` text, in order
};

// Reads `faults:` of a campaign spec; each possible fault is checked against `scenario` as a scenario's
// own faults are (kind, target, parameters, times within the run), so a bad entry is a ConfigError naming
// the file, the line and the field.
FaultSpace read_fault_space(Fields& top, const Scenario& scenario);

// The stream of the project's seeded generator (hil::device::Rng) that trial k draws its fault from.
uint64_t fault_draw_stream(uint64_t trial_index);

// Trial k's fault as its `--fault` text (fault_option_text of the parsed fault): drawn from
// Rng::for_stream(campaign_seed, fault_draw_stream(k)), or the exhaustive list's entry trial_in_row / seeds.
std::string trial_fault_text(const FaultSpace& space, uint64_t campaign_seed, uint64_t trial_index, uint64_t trial_in_row);

// The fault of a `--fault` text, checked against `scenario` and added to it (parse_fault_option, add_faults).
void add_fault_text(Scenario& scenario, const std::string& text);

}  // namespace hil::harness
