// The subcommands of `hil`, one file each. Each adds itself to the application and returns how to run it.
// Exit codes (README): 0 done; 1 ran, but a pass criterion failed; 2 bad input, nothing written; 3 a node
// failed (the folder says where); 4 any other error; 130 interrupted.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace hil::cli {

constexpr int kExitCriteriaFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitNodeFailure = 3;
constexpr int kExitOtherError = 4;
constexpr int kExitInterrupted = 130;

// A subcommand as registered: CLI11's parser for it, and its body (called only when it was parsed).
struct Command {
  CLI::App* parser = nullptr;
  std::function<int()> run;
};

Command add_run_command(CLI::App& hil);           // hil run SCENARIO
Command add_characterize_command(CLI::App& hil);  // hil characterize
Command add_calibrate_command(CLI::App& hil);     // hil calibrate
Command add_campaign_command(CLI::App& hil);      // hil campaign SPEC
Command add_merge_command(CLI::App& hil);         // hil merge SPEC SHARD...
Command add_campaign_worker_command(CLI::App& hil);  // hil campaign-worker SPEC (started by hil campaign)
CLI::App* add_radio_command(CLI::App& hil);          // hil radio: the group of radio tools
Command add_radio_decode_command(CLI::App& radio);   // hil radio decode FILE
Command add_test_command(CLI::App& hil);          // hil test SUITE...
Command add_diff_command(CLI::App& hil);          // hil diff RUN_A RUN_B
Command add_radio_replay_command(CLI::App& radio);   // hil radio replay FILE

// The folder of named device profiles: `dir`, or the installed default when it is empty.
std::filesystem::path profiles_or_default(const std::string& dir);

}  // namespace hil::cli
