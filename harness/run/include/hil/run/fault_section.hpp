// The faults of a scenario (`faults:`), of a command line (`--fault`) and of a campaign's trial: one
// reader for all three, docs/fault-injection.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hil/run/yaml_fields.hpp"

namespace hil::harness {

// Reads the scenario's `faults:` list into s.faults, checked against the profile's channels and the
// run's duration; throws ConfigError naming the file, the line and the field.
void read_fault_section(Fields& top, Scenario& s);

// One fault as a command line gives it: "kind=sensor_stuck_at,target=gyro_y,start_s=1.3,value=1.5"
// (the list entry's fields, comma-separated); throws OptionError starting with "--fault".
ScenarioFault parse_fault_option(const std::string& text);

// The `--fault` text that parse_fault_option reads back into the same fault (a trial's reproduction line).
std::string fault_option_text(const ScenarioFault& fault);

// Checks faults added after loading (command line, campaign draws) as read_fault_section checks the
// file's, and numbers them after the file's; throws OptionError naming the fault.
void add_faults(Scenario& s, const std::vector<ScenarioFault>& faults);

// ---- What the runner needs to know of a fault ----

// The part of the loop that applies a fault (docs/fault-injection.md).
enum class FaultApplier { device, firmware, radio, node };
FaultApplier fault_applier(const ScenarioFault& fault);

// Every kind name a `faults:` entry may give: hil.v1.Fault.Kind's, then node_crash and node_hang.
std::vector<std::string> fault_kind_names();

// The parameter fields the kind takes ("value", "rate_per_s", "bit", "offset", "parameters"), in that order.
std::vector<std::string> fault_parameter_fields(const std::string& kind);

// The seed of fault `id`'s own random stream in a run of seed `run_seed`: the first output of
// hil::device::Rng::for_stream(run_seed, kFaultDrawStreams + id) (docs/fault-injection.md).
inline constexpr uint64_t kFaultDrawStreams = 0x4641554C54000000ull;  // "FAULT"
uint64_t fault_draw_seed(uint64_t run_seed, uint32_t id);

}  // namespace hil::harness
