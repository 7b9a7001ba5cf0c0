// The radio channel's section of a scenario (`radio:`) over its defaults in the device profile
// (`radio.channel`), docs/scenarios.md "Radio channel".
#pragma once

#include "hil/run/yaml_fields.hpp"

namespace hil::harness {

// Reads the profile's `radio.channel` (s.profile_file), then the scenario's `radio:` over it field by field.
void read_radio_section(Fields& top, Scenario& s);

}  // namespace hil::harness
