// hil: the harness's command line.
//   hil run SCENARIO [--out DIR] [--seed N] [--duration S] [--transport inproc|ipc|tcp] ...
// Exit codes: 0 run complete; 2 bad input (nothing written); 3 a node failed (the folder says where);
// 4 any other error.
#include <CLI/CLI.hpp>

#include <csignal>
#include <iostream>

#include "hil/harness/config.hpp"
#include "hil/harness/runner.hpp"
#include "hil/transport/node.hpp"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitNodeFailure = 3;
constexpr int kExitOtherError = 4;
constexpr int kExitInterrupted = 130;

void on_interrupt(int) { hil::harness::request_stop(); }

}  // namespace

int main(int argc, char** argv) {
  hil::transport::keep_large_buffers_on_heap();
  CLI::App app{"hil: hardware-in-the-loop harness of the wearable inertial unit"};
  app.require_subcommand(1);

  std::string scenario_file, out_dir, transport = "ipc", profiles_dir;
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
  run->add_flag("--force", force, "replace the output folder if it exists");
  run->add_flag("--quiet", quiet, "print nothing on success");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }

  try {
    hil::harness::Scenario scenario = hil::harness::load_scenario(
        scenario_file, profiles_dir.empty() ? hil::harness::default_profiles_dir() : std::filesystem::path(profiles_dir));
    if (seed) scenario.seed = *seed;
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
