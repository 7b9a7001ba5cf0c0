// `hil radio replay FILE`: a capture fed through the receiver again, from bytes alone (docs/radio-channel.md).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hil/radio/radio_replay.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"
#include "hil/report/file_io.hpp"

namespace hil::cli {
namespace {

struct ReplayArgs {
  std::string capture, out_dir, scenario_file, profile, profiles_dir;
  bool force = false;
};

// The profile of the conversion: the scenario's (board layout applied), a named or given profile, or the
// one named in the summary.json beside the capture.
hil::v1::DeviceProfile replay_profile(const ReplayArgs& args) {
  const auto profiles = profiles_or_default(args.profiles_dir);
  if (!args.scenario_file.empty()) return hil::harness::load_scenario(args.scenario_file, profiles).profile;
  std::string name = args.profile;
  if (name.empty()) {
    const auto summary_file = std::filesystem::path(args.capture).parent_path() / "summary.json";
    if (!std::filesystem::exists(summary_file)) {
      throw hil::harness::UsageError("--profile or --scenario: needed, no summary.json beside " + args.capture);
    }
    const auto summary = nlohmann::json::parse(hil::harness::read_file(summary_file), nullptr, false);
    if (!summary.is_object() || !summary.contains("device_profile") || !summary["device_profile"].is_string()) {
      throw hil::harness::UsageError(summary_file.string() + ": no device_profile; give --profile or --scenario");
    }
    name = summary["device_profile"].get<std::string>();
  }
  const std::filesystem::path as_file(name);
  return hil::harness::load_profile(std::filesystem::exists(as_file) ? as_file : profiles / (name + ".yaml"));
}

int replay(const ReplayArgs& args) {
  if (!std::filesystem::is_regular_file(args.capture)) {
    throw hil::harness::UsageError(args.capture + ": no such capture file");
  }
  const auto profile = replay_profile(args);
  const auto summary = hil::harness::replay_radio_capture(args.capture, profile, args.out_dir, args.force);
  const auto& r = summary["radio"];
  std::cout << "packets received " << r["packets_received"] << ", CRC rejected " << r["crc_rejected"]
            << ", header rejected " << r["header_rejected"] << ", sequence gaps " << r["sequence_gaps"]
            << ", duplicates " << r["duplicates"] << "\n";
  if (!args.out_dir.empty()) std::cout << "output: " << args.out_dir << "\n";
  return 0;
}

}  // namespace

Command add_radio_replay_command(CLI::App& radio) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* p = radio.add_subcommand("replay", "feed a capture's received uplink through the receiver again");
  p->add_option("capture", args->capture, "radio.pcapng (its uplink-received blocks) or radio.bin")->required();
  p->add_option("--out", args->out_dir, "folder for samples.csv and summary.json (none: print the counters only)");
  p->add_option("--scenario", args->scenario_file, "the run's scenario: its profile and board layout");
  p->add_option("--profile", args->profile, "a profile name or file (default: the summary.json beside the capture)");
  p->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  p->add_flag("--force", args->force, "replace --out if it exists");
  return {p, [args] { return replay(*args); }};
}

}  // namespace hil::cli
