// hil: the harness's command line.
//   hil run SCENARIO [--out DIR] [--seed N] [--duration S] [--transport inproc|ipc|tcp] ...
//   hil characterize [--profile NAME|PATH] [--out DIR] [--seed N] [--channels a,b] [--allan-duration S] [--force]
// Exit codes: 0 run complete; 2 bad input (nothing written); 3 a node failed (the folder says where);
// 4 any other error.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <csignal>
#include <iostream>
#include <sstream>

#include "hil/harness/calibration.hpp"
#include "hil/harness/campaign.hpp"
#include "hil/harness/campaign_report.hpp"
#include "hil/harness/characterize.hpp"
#include "hil/harness/config.hpp"
#include "hil/harness/runner.hpp"
#include "hil/transport/node.hpp"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitNodeFailure = 3;
constexpr int kExitOtherError = 4;
constexpr int kExitInterrupted = 130;

void on_interrupt(int) { hil::harness::request_stop(); }

// Runs a command's body and maps what went wrong to the exit codes above, with the message on stderr.
template <typename Body>
int with_exit_codes(Body body) {
  try {
    return body();
  } catch (const hil::harness::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const hil::harness::UsageError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitOtherError;
  }
}

struct CharacterizeArgs {
  std::string profile = "paper", out_dir, channels, profiles_dir;
  uint64_t seed = 1;
  std::optional<double> allan_duration_s;
  bool force = false;
};

// `hil characterize`: the bench characterisation of the chains (docs/characterization.md). The folder is
// written under a temporary name and renamed when complete, as `hil run` does.
int run_characterize(const CharacterizeArgs& args) {
  namespace fs = std::filesystem;
  const bool is_path = args.profile.find('/') != std::string::npos || args.profile.ends_with(".yaml");
  const fs::path profiles = args.profiles_dir.empty() ? hil::harness::default_profiles_dir() : fs::path(args.profiles_dir);
  const fs::path profile_file = is_path ? fs::path(args.profile) : profiles / (args.profile + ".yaml");
  if (!fs::exists(profile_file)) {
    throw hil::harness::UsageError("--profile: no profile '" + args.profile + "' (looked for " + profile_file.string() + ")");
  }
  const hil::v1::DeviceProfile profile = hil::harness::load_profile(profile_file);

  hil::harness::CharacterizeOptions options;
  options.seed = args.seed;
  std::stringstream names(args.channels);
  for (std::string name; std::getline(names, name, ',');) {
    if (name.empty()) throw hil::harness::UsageError("--channels: an empty channel name in '" + args.channels + "'");
    options.channels.push_back(name);
  }
  if (args.allan_duration_s) {
    if (!(*args.allan_duration_s >= 10 && *args.allan_duration_s <= 1e6)) {
      throw hil::harness::UsageError("--allan-duration: must be in [10, 1e6] virtual seconds");
    }
    options.allan_duration_s = *args.allan_duration_s;
  }
  const fs::path final_dir = args.out_dir.empty() ? fs::path("runs") / ("characterize-" + profile.name()) : fs::path(args.out_dir);
  if (fs::exists(final_dir) && !args.force) {
    throw hil::harness::UsageError("output folder " + final_dir.string() + " exists: choose another --out or pass --force");
  }
  const fs::path parent = final_dir.has_parent_path() ? final_dir.parent_path() : fs::path(".");
  fs::create_directories(parent);
  const fs::path partial = parent / ("." + final_dir.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(partial);
  fs::create_directories(partial);
  options.out_dir = partial;
  try {
    const auto result = hil::harness::characterize(profile, options);
    if (args.force) fs::remove_all(final_dir);
    fs::rename(partial, final_dir);
    std::cout << hil::harness::characterization_table(result) << "output: " << final_dir.string() << "\n";
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(partial, ignored);
    throw;
  }
  return 0;
}

struct CampaignArgs {
  std::string spec_file, out_dir, shard, profiles_dir;
  int jobs = 1;
  bool resume = false, force = false;
  std::vector<std::string> shard_dirs;
};

std::filesystem::path profiles_or_default(const std::string& dir) {
  return dir.empty() ? hil::harness::default_profiles_dir() : std::filesystem::path(dir);
}

struct CalibrateArgs {
  std::string faces = "scenarios/calibration_static_faces.yaml", rates = "scenarios/calibration_constant_rates.yaml",
              oven = "scenarios/calibration_oven.yaml", out_dir, profiles_dir;
  std::optional<uint64_t> seed;
  bool no_oven = false, force = false;
};

// `hil calibrate`: the paper's calibration procedures through the whole loop (docs/reconstruction.md).
int run_calibrate_command(const CalibrateArgs& args) {
  hil::harness::CalibrateOptions options;
  options.faces_scenario = args.faces;
  options.rates_scenario = args.rates;
  if (!args.no_oven) options.oven_scenario = args.oven;
  options.profiles_dir = profiles_or_default(args.profiles_dir);
  options.seed = args.seed;
  options.force = args.force;
  for (const auto& f : {options.faces_scenario, options.rates_scenario, options.oven_scenario}) {
    if (!f.empty() && !std::filesystem::exists(f)) throw hil::harness::UsageError("no scenario file " + f.string());
  }
  options.out_dir = args.out_dir.empty() ? std::filesystem::path("runs") / ("calibration-seed" + (args.seed ? std::to_string(*args.seed) : std::string("1")))
                                         : std::filesystem::path(args.out_dir);
  const auto outcome = hil::harness::run_calibration(options);
  std::cout << outcome.table << "output: " << options.out_dir.string() << " (calibration.json, nvm.bin)\n";
  return 0;
}

// `hil campaign SPEC`: the trials of a campaign spec in parallel worker processes (docs/campaigns.md).
int run_campaign_command(const CampaignArgs& args) {
  const auto spec = hil::harness::load_campaign_spec(args.spec_file, profiles_or_default(args.profiles_dir));
  hil::harness::CampaignOptions options;
  options.out_dir = args.out_dir.empty() ? std::filesystem::path("runs") / ("campaign-" + spec.name) : std::filesystem::path(args.out_dir);
  options.jobs = args.jobs;
  options.resume = args.resume;
  options.force = args.force;
  if (!args.shard.empty()) {
    options.shard = hil::harness::parse_shard(args.shard);
  } else if (const auto from_env = hil::harness::shard_from_environment()) {
    options.shard = *from_env;
  }
  if (options.shard.count > 1 && args.out_dir.empty()) {
    options.out_dir += "-shard" + std::to_string(options.shard.index) + "of" + std::to_string(options.shard.count);
  }
  options.worker_executable = std::filesystem::read_symlink("/proc/self/exe");
  options.profiles_dir = args.profiles_dir;
  options.progress_bar = ::isatty(STDERR_FILENO) != 0;
  const auto outcome = hil::harness::run_campaign(spec, options);
  std::cout << hil::harness::read_campaign_table(options.out_dir) << "output: " << options.out_dir.string() << "\n";
  if (outcome.interrupted) return kExitInterrupted;
  return outcome.passed ? 0 : 1;
}

int run_merge_command(const CampaignArgs& args) {
  const auto spec = hil::harness::load_campaign_spec(args.spec_file, profiles_or_default(args.profiles_dir));
  if (args.out_dir.empty()) throw hil::harness::UsageError("--out: the merged campaign's folder is required");
  std::vector<std::filesystem::path> dirs(args.shard_dirs.begin(), args.shard_dirs.end());
  const auto outcome = hil::harness::merge_campaigns(spec, dirs, args.out_dir, args.force);
  std::cout << hil::harness::read_campaign_table(args.out_dir) << "output: " << args.out_dir << "\n";
  return outcome.passed ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  hil::transport::keep_large_buffers_on_heap();
  CLI::App app{"hil: hardware-in-the-loop harness of the wearable inertial unit"};
  app.require_subcommand(1);

  std::string scenario_file, out_dir, transport = "ipc", profiles_dir, rig_cache_dir;
  std::optional<uint64_t> seed;
  std::optional<double> duration_s, quantum_ms;
  double node_timeout_s = 10.0;
  bool force = false, quiet = false;
  std::vector<std::string> faults;

  CLI::App* run = app.add_subcommand("run", "run a scenario through rig, device, firmware and receiver");
  run->add_option("scenario", scenario_file, "scenario file (scenarios/*.yaml)")->required();
  run->add_option("--out", out_dir, "output folder (default runs/<scenario>-seed<N>)");
  run->add_option("--seed", seed, "seed of every random draw (overrides the scenario's)");
  run->add_option("--duration", duration_s, "virtual seconds to run (overrides the scenario's)");
  run->add_option("--transport", transport, "inproc | ipc | tcp")->check(CLI::IsMember({"inproc", "ipc", "tcp"}));
  run->add_option("--quantum-ms", quantum_ms, "lockstep quantum in ms (overrides the scenario's)");
  run->add_option("--profiles", profiles_dir, "folder of named device profiles");
  run->add_option("--node-timeout-s", node_timeout_s, "wall seconds a node may take to answer a frame")
      ->check(CLI::Range(0.1, 3600.0));
  run->add_option("--inject-node-fault", faults, "NODE:crash@S or NODE:hang@S (virtual seconds), for tests");
  run->add_option("--rig-cache", rig_cache_dir, "folder where servo trajectories are kept and reused across runs");
  run->add_flag("--force", force, "replace the output folder if it exists");
  run->add_flag("--quiet", quiet, "print nothing on success");

  CharacterizeArgs char_args;
  CLI::App* characterize = app.add_subcommand(
      "characterize", "bench characterisation of the analog chains: Bode sweep, static transfer, noise, Allan deviation");
  characterize->add_option("--profile", char_args.profile, "device profile: a name (ideal, paper, worn) or a path (default paper)");
  characterize->add_option("--out", char_args.out_dir, "output folder (default runs/characterize-<profile>)");
  characterize->add_option("--seed", char_args.seed, "seed of the sensors' errors and of the noise (default 1)");
  characterize->add_option("--channels", char_args.channels, "channels to characterise, e.g. gyro_x,acc_z (default all 7)");
  characterize->add_option("--allan-duration", char_args.allan_duration_s, "virtual seconds of the static record (default 600)");
  characterize->add_option("--profiles", char_args.profiles_dir, "folder of named device profiles");
  characterize->add_flag("--force", char_args.force, "replace the output folder if it exists");

  CalibrateArgs calibrate_args;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "the paper's calibration through the whole loop: static faces, constant rates, oven → calibration.json, nvm.bin");
  calibrate->add_option("--faces", calibrate_args.faces, "static-faces scenario (default scenarios/calibration_static_faces.yaml)");
  calibrate->add_option("--rates", calibrate_args.rates, "constant-rates scenario (default scenarios/calibration_constant_rates.yaml)");
  calibrate->add_option("--oven", calibrate_args.oven, "oven scenario for the thermal table (default scenarios/calibration_oven.yaml)");
  calibrate->add_flag("--no-oven", calibrate_args.no_oven, "keep the profile's nominal thermal table");
  calibrate->add_option("--seed", calibrate_args.seed, "the unit's seed (overrides the scenarios')");
  calibrate->add_option("--out", calibrate_args.out_dir, "output folder (default runs/calibration-seed<N>)");
  calibrate->add_option("--profiles", calibrate_args.profiles_dir, "folder of named device profiles");
  calibrate->add_flag("--force", calibrate_args.force, "replace the output folder if it exists");

  CampaignArgs campaign_args;
  CLI::App* campaign = app.add_subcommand("campaign", "run the seeded trials of a campaign spec in parallel, resumable");
  campaign->add_option("spec", campaign_args.spec_file, "campaign spec (scenarios/campaigns/*.yaml)")->required();
  campaign->add_option("--out", campaign_args.out_dir, "campaign folder (default runs/campaign-<name>)");
  campaign->add_option("-j,--jobs", campaign_args.jobs, "worker processes (default 1)")->check(CLI::Range(1, 256));
  campaign->add_option("--shard", campaign_args.shard,
                       "I/N: run only trials k with k mod N = I (default: from SLURM_ARRAY_TASK_ID/COUNT or "
                       "JOB_COMPLETION_INDEX with HIL_SHARD_COUNT)");
  campaign->add_option("--profiles", campaign_args.profiles_dir, "folder of named device profiles");
  campaign->add_flag("--resume", campaign_args.resume, "continue the campaign in --out: run only the trials it lacks");
  campaign->add_flag("--force", campaign_args.force, "discard the campaign folder if it exists and start again");

  CLI::App* merge = app.add_subcommand("merge", "combine the folders of a sharded campaign into one report");
  merge->add_option("spec", campaign_args.spec_file, "the campaign spec the shards ran")->required();
  merge->add_option("shards", campaign_args.shard_dirs, "the shards' campaign folders")->required();
  merge->add_option("--out", campaign_args.out_dir, "folder of the merged report")->required();
  merge->add_option("--profiles", campaign_args.profiles_dir, "folder of named device profiles");
  merge->add_flag("--force", campaign_args.force, "replace --out if it exists");

  // Started by `hil campaign` itself: trial indices on stdin, one result line each on stdout.
  CLI::App* worker = app.add_subcommand("campaign-worker", "")->group("");
  worker->add_option("spec", campaign_args.spec_file)->required();
  worker->add_option("--profiles", campaign_args.profiles_dir);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }

  if (characterize->parsed()) return with_exit_codes([&] { return run_characterize(char_args); });
  if (calibrate->parsed()) return with_exit_codes([&] { return run_calibrate_command(calibrate_args); });
  if (campaign->parsed()) return with_exit_codes([&] { return run_campaign_command(campaign_args); });
  if (merge->parsed()) return with_exit_codes([&] { return run_merge_command(campaign_args); });
  if (worker->parsed()) {
    return with_exit_codes([&] {
      return hil::harness::campaign_worker(
          hil::harness::load_campaign_spec(campaign_args.spec_file, profiles_or_default(campaign_args.profiles_dir)));
    });
  }

  return with_exit_codes([&]() -> int {
    hil::harness::Scenario scenario = hil::harness::load_scenario(
        scenario_file, profiles_dir.empty() ? hil::harness::default_profiles_dir() : std::filesystem::path(profiles_dir),
        seed);
    if (duration_s) {
      if (!(*duration_s > 0)) throw hil::harness::UsageError("--duration: must be > 0");
      scenario.duration_s = *duration_s;
    }
    if (quantum_ms) {
      const auto q = static_cast<int64_t>(std::llround(*quantum_ms * 1e6));
      if (q <= 0 || q % scenario.profile.analog_step_ns() != 0) {
        throw hil::harness::UsageError("--quantum-ms: must be a positive multiple of the analog step (" +
                                       std::to_string(scenario.profile.analog_step_ns()) + " ns)");
      }
      scenario.quantum_ns = q;
    }
    hil::harness::RunOptions options;
    options.transport = hil::transport::parse_kind(transport);
    options.out_dir = out_dir.empty() ? std::filesystem::path("runs") / (scenario.name + "-seed" + std::to_string(scenario.seed))
                                      : std::filesystem::path(out_dir);
    options.force = force;
    // Absolute: the rig node may run as its own process.
    if (!rig_cache_dir.empty()) options.rig_cache_dir = std::filesystem::absolute(rig_cache_dir);
    options.node_timeout_s = node_timeout_s;
    options.scenario_file_label = scenario_file;
    for (const auto& f : faults) options.faults.push_back(hil::harness::parse_node_fault(f));
    if (options.transport == hil::transport::Kind::inproc) {
      for (const auto& f : options.faults) {
        if (f.fault.kind() == hil::v1::NodeFault::KIND_CRASH) {
          throw hil::harness::UsageError("--inject-node-fault: a crash needs the node in its own process (--transport ipc or tcp)");
        }
      }
    }

    try {
      // Ctrl-C ends the run at the end of its quantum, with everything so far written and the run marked.
      std::signal(SIGINT, on_interrupt);
      std::signal(SIGTERM, on_interrupt);
      const auto result = hil::harness::run_scenario(scenario, options);
      if (!quiet || result.interrupted) std::cout << result.table << "output: " << options.out_dir.string() << "\n";
      return result.interrupted ? kExitInterrupted : 0;
    } catch (const hil::harness::NodeFailure& e) {
      std::cerr << "error: " << e.what() << "\n";
      std::cerr << "partial results: " << options.out_dir.string() << " (summary.json has status \"failed\")\n";
      return kExitNodeFailure;
    }
  });
}
