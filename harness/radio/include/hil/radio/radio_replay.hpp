// `hil radio replay`: a capture's received uplink fed through the PC's receiver again, from bytes alone
// (docs/radio-channel.md, "Replay").
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hil/v1/frames.pb.h"

namespace hil::harness {

// Feeds the capture's `uplink-received` blocks (radio.pcapng) or its bytes (radio.bin, the unimpaired
// case: what was sent is what was received) through a Receiver with `profile`'s conversion, and writes
// samples.csv and summary.json (radio counters, channels, firmware status) into out_dir, whole or not at
// all. Returns the summary. Throws std::invalid_argument naming the file and the damage for a malformed capture,
// std::invalid_argument when out_dir exists and force is not set.
nlohmann::json replay_radio_capture(const std::filesystem::path& capture, const hil::v1::DeviceProfile& profile,
                                    const std::filesystem::path& out_dir, bool force);

}  // namespace hil::harness
