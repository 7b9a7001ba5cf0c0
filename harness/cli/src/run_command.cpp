// `hil run SCENARIO`: one scenario through rig, device, firmware and receiver (README, docs/scenarios.md).
#include <cmath>
#include <csignal>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::cli {
namespace {

struct RunArgs {
  std::string scenario_file, out_dir, transport = "ipc", profiles_dir, rig_cache_dir;
  std::optional<uint64_t> seed;
  std::optional<double> duration_s, quantum_ms;
  double node_timeout_s = 10.0;
  bool force = false, quiet = false;
  std::vector<std::string> faults;
};

void on_interrupt(int) { hil::harness::request_stop(); }

// The command line's overrides applied to the loaded scenario; throws UsageError naming the option.
void apply_overrides(const RunArgs& args, hil::harness::Scenario& scenario) {
  if (args.duration_s) {
    if (!(*args.duration_s > 0)) throw hil::harness::UsageError("--duration: must be > 0");
    scenario.duration_s = *args.duration_s;
  }
  if (args.quantum_ms) {
    const auto q = static_cast<int64_t>(std::llround(*args.quantum_ms * 1e6));
    if (q <= 0 || q % scenario.profile.analog_step_ns() != 0) {
      throw hil::harness::UsageError("--quantum-ms: must be a positive multiple of the analog step (" +
                                     std::to_string(scenario.profile.analog_step_ns()) + " ns)");
    }
    scenario.quantum_ns = q;
  }
}

hil::harness::RunOptions run_options(const RunArgs& args, const hil::harness::Scenario& scenario) {
  hil::harness::RunOptions options;
  options.transport = hil::transport::parse_kind(args.transport);
  options.out_dir = args.out_dir.empty()
                        ? std::filesystem::path("runs") / (scenario.name + "-seed" + std::to_string(scenario.seed))
                        : std::filesystem::path(args.out_dir);
  options.force = args.force;
  // Absolute: the rig node may run as its own process.
  if (!args.rig_cache_dir.empty()) options.rig_cache_dir = std::filesystem::absolute(args.rig_cache_dir);
  options.node_timeout_s = args.node_timeout_s;
  options.scenario_file_label = args.scenario_file;
  for (const auto& f : args.faults) options.faults.push_back(hil::harness::parse_node_fault(f));
  if (options.transport == hil::transport::Kind::inproc) {
    for (const auto& f : options.faults) {
      if (f.fault.kind() == hil::v1::NodeFault::KIND_CRASH) {
        throw hil::harness::UsageError(
            "--inject-node-fault: a crash needs the node in its own process (--transport ipc or tcp)");
      }
    }
  }
  return options;
}

int run(const RunArgs& args) {
  hil::harness::Scenario scenario =
      hil::harness::load_scenario(args.scenario_file, profiles_or_default(args.profiles_dir), args.seed);
  apply_overrides(args, scenario);
  const hil::harness::RunOptions options = run_options(args, scenario);
  try {
    // Ctrl-C ends the run at the end of its quantum, with everything so far written and the run marked.
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    const auto result = hil::harness::run_scenario(scenario, options);
    if (!args.quiet || result.interrupted) std::cout << result.table << "output: " << options.out_dir.string() << "\n";
    return result.interrupted ? kExitInterrupted : 0;
  } catch (const hil::harness::NodeFailure& e) {
    std::cerr << "error: " << e.what() << "\n";
    std::cerr << "partial results: " << options.out_dir.string() << " (summary.json has status \"failed\")\n";
    return kExitNodeFailure;
  }
}

}  // namespace

Command add_run_command(CLI::App& hil) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run_parser = hil.add_subcommand("run", "run a scenario through rig, device, firmware and receiver");
  run_parser->add_option("scenario", args->scenario_file, "scenario file (scenarios/*.yaml)")->required();
  run_parser->add_option("--out", args->out_dir, "output folder (default runs/<scenario>-seed<N>)");
  run_parser->add_option("--seed", args->seed, "seed of every random draw (overrides the scenario's)");
  run_parser->add_option("--duration", args->duration_s, "virtual seconds to run (overrides the scenario's)");
  run_parser->add_option("--transport", args->transport, "inproc | ipc | tcp")
      ->check(CLI::IsMember({"inproc", "ipc", "tcp"}));
  run_parser->add_option("--quantum-ms", args->quantum_ms, "lockstep quantum in ms (overrides the scenario's)");
  run_parser->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  run_parser->add_option("--node-timeout-s", args->node_timeout_s, "wall seconds a node may take to answer a frame")
      ->check(CLI::Range(0.1, 3600.0));
  run_parser->add_option("--inject-node-fault", args->faults, "NODE:crash@S or NODE:hang@S (virtual seconds), for tests");
  run_parser->add_option("--rig-cache", args->rig_cache_dir, "folder where servo trajectories are kept and reused across runs");
  run_parser->add_flag("--force", args->force, "replace the output folder if it exists");
  run_parser->add_flag("--quiet", args->quiet, "print nothing on success");
  return {run_parser, [args] { return run(*args); }};
}

}  // namespace hil::cli
