// hil-bench --fault-campaign: a fault campaign run twice as a user runs it, with its golden twins shared
// per seed and with one twin per trial, timed from outside (docs/performance.md, "Fault campaigns").
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace hil::bench {

// Runs `hil campaign SPEC -j JOBS [--shard SHARD] --twin-per-trial` and then the same with shared twins,
// each into scratch, and prints CPU seconds (the campaign and every process it waited for), wall seconds
// and whether the two gave the same outcome, trial for trial. Throws if a campaign fails to run.
nlohmann::json fault_campaign_figures(const std::string& spec_file, const std::string& shard, int jobs,
                                      const std::filesystem::path& scratch);

// Runs `hil campaign SPEC -j JOBS [--shard SHARD]` once into scratch, timed from outside, and prints its
// trials, wall seconds, trials per second and CPU seconds per trial (the paper's tables: Table II's 1000
// trials of 4 s is the speed issue's campaign row). Throws if the campaign fails to run.
nlohmann::json campaign_rate_figures(const std::string& spec_file, const std::string& shard, int jobs,
                                     const std::filesystem::path& scratch);

}  // namespace hil::bench
