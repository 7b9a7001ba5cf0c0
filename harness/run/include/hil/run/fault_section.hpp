// The faults of a scenario (`faults:`), of a command line (`--fault`) and of a campaign's trial: one
// reader for all three, docs/fault-injection.md.
#pragma once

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

}  // namespace hil::harness
