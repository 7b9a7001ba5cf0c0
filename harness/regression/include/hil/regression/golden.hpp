// Golden runs kept in the repository in a compact form: per stream its record count, a hash of each
// device second and of the whole stream, so that a run that differs is localised to the stream and the
// second without storing the streams (docs/testing.md, "Golden runs and the first divergence").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/regression/streams.hpp"

namespace hil::harness {

// The golden of a run folder's streams: {format, scenario, seed, duration_s, streams: {NAME: {records,
// sha256, seconds: [16 hex digits per device second]}}}. The radio stream's sha256 is that of radio.bin.
nlohmann::json golden_of_run(const std::filesystem::path& run_dir, const nlohmann::json& summary);

// Where `run` departs from `golden`: {matches, streams: {NAME: {matches, records_golden, records_run,
// first_differing_second, seconds_differing}}, first: "stream NAME from device second S"}.
nlohmann::json compare_with_golden(const nlohmann::json& golden, const nlohmann::json& run);

// DIR/<scenario name>.json.
std::filesystem::path golden_file(const std::filesystem::path& dir, const std::string& scenario);

// The comparison as printed by `hil run --golden`.
std::string format_golden_comparison(const nlohmann::json& comparison, const std::filesystem::path& file);

}  // namespace hil::harness
