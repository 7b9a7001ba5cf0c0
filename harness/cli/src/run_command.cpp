// `hil run SCENARIO`: one scenario through rig, device, firmware and receiver (README, docs/scenarios.md).
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <functional>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hil/faults/golden_twin.hpp"
#include "hil/regression/expectations.hpp"
#include "hil/regression/golden.hpp"
#include "hil/report/file_io.hpp"
#include "hil/report/junit.hpp"
#include "hil/run/fault_section.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::cli {
namespace {

struct RunArgs {
  std::string scenario_file, out_dir, transport = "ipc", profiles_dir, rig_cache_dir, golden_dir;
  bool bless = false;
  hil::harness::RunOverrides overrides;  // --seed, --duration, --quantum-ms as typed: checked by the loader
  double node_timeout_s = 10.0;
  bool force = false, quiet = false, no_plots = false;
  std::vector<std::string> faults;
  std::vector<std::string> unit_faults;    // --fault TEXT: a `faults:` entry (docs/fault-injection.md)
  std::vector<std::string> node_commands;  // NAME=COMMAND
  std::string firmware;                    // --firmware PATH: node_commands' firmware=PATH
  std::string trace_file, trace_window;    // --trace FILE.fst, --trace-window T1:T2 (checked by parse_waveform_trace)
  std::string twin_dir;                    // --twin DIR: the golden twin the faulty run is classified against
};

void on_interrupt(int) { hil::harness::request_stop(); }

// --rig-cache must be a writable folder or creatable as one: found out now, not by the rig mid-run.
void check_rig_cache(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path existing = fs::absolute(dir);
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  const bool is_dir = fs::is_directory(existing, ec);
  if (existing == fs::absolute(dir) && !is_dir) {
    throw hil::harness::UsageError("--rig-cache: " + dir.string() + " is not a folder");
  }
  if (!is_dir) {
    throw hil::harness::UsageError("--rig-cache: cannot create " + dir.string() + ": " + existing.string() + " is not a folder");
  }
  if (::access(existing.c_str(), W_OK | X_OK) != 0) {
    throw hil::harness::UsageError("--rig-cache: " + existing.string() + " is not writable");
  }
}

// --node NAME=COMMAND: the node's own program (a Python rig, a firmware build of the user's) instead of
// build/bin/hil-NAME. COMMAND is split at spaces (no quoting); its first word must be an executable.
std::map<std::string, std::vector<std::string>> parse_node_commands(const std::vector<std::string>& specs,
                                                                    hil::transport::Kind transport) {
  std::map<std::string, std::vector<std::string>> commands;
  for (const auto& spec : specs) {
    const auto eq = spec.find('=');
    const std::string name = spec.substr(0, eq);
    if (eq == std::string::npos || (name != "rig" && name != "device" && name != "firmware")) {
      throw hil::harness::UsageError("--node: expected rig=COMMAND, device=COMMAND or firmware=COMMAND, got '" + spec + "'");
    }
    std::vector<std::string> argv;
    std::istringstream words(spec.substr(eq + 1));
    for (std::string w; words >> w;) argv.push_back(w);
    if (argv.empty()) throw hil::harness::UsageError("--node " + name + ": no command");
    if (::access(argv.front().c_str(), X_OK) != 0) {
      throw hil::harness::UsageError("--node " + name + ": " + argv.front() + " is not an executable");
    }
    argv.front() = std::filesystem::absolute(argv.front()).string();
    if (!commands.emplace(name, argv).second) throw hil::harness::UsageError("--node " + name + ": given twice");
  }
  if (!commands.empty() && transport == hil::transport::Kind::inproc) {
    throw hil::harness::UsageError("--node: a node of its own runs as a process (--transport ipc or tcp)");
  }
  return commands;
}

hil::harness::RunOptions run_options(const RunArgs& args, const hil::harness::Scenario& scenario) {
  hil::harness::RunOptions options;
  options.transport = hil::transport::parse_kind(args.transport);
  options.out_dir = args.out_dir.empty()
                        ? std::filesystem::path("runs") / (scenario.name + "-seed" + std::to_string(scenario.seed))
                        : std::filesystem::path(args.out_dir);
  options.force = args.force;
  options.plots = !args.no_plots;
  // Absolute: the rig node may run as its own process.
  if (!args.rig_cache_dir.empty()) options.rig_cache_dir = std::filesystem::absolute(args.rig_cache_dir);
  options.node_timeout_s = args.node_timeout_s;
  options.scenario_file_label = args.scenario_file;
  for (const auto& f : args.faults) options.faults.push_back(hil::harness::parse_node_fault(f));
  std::vector<std::string> node_specs = args.node_commands;
  if (!args.firmware.empty()) node_specs.push_back("firmware=" + args.firmware);
  options.node_commands = parse_node_commands(node_specs, options.transport);
  if (!args.trace_file.empty() || !args.trace_window.empty()) {
    options.trace = hil::harness::parse_waveform_trace(args.trace_file, args.trace_window, scenario.duration_s, args.force,
                                                       options.out_dir);
  }
  if (options.transport == hil::transport::Kind::inproc) {
    for (const auto& f : options.faults) {
      if (f.fault.kind() == hil::v1::NodeFault::KIND_CRASH) {
        throw hil::harness::UsageError(
            "--inject-node-fault: a crash needs the node in its own process (--transport ipc or tcp)");
      }
    }
    for (const auto& f : scenario.faults) {
      if (f.kind != "node_crash") continue;
      const std::string where = f.line > 0 ? scenario.file.string() + ":" + std::to_string(f.line) + ": faults[" +
                                                 std::to_string(f.fault.id()) + "].kind"
                                           : "--fault '" + hil::harness::fault_option_text(f) + "': kind";
      throw hil::harness::UsageError(where + ": node_crash needs the node in its own process (--transport ipc or tcp)");
    }
  }
  return options;
}

// What a run is judged by after it ends: its expectations and its golden.
struct Verdicts {
  std::vector<hil::harness::ExpectationResult> expectations;
  std::optional<nlohmann::json> golden;  // the comparison with the stored golden
  std::string golden_report;             // what is printed about it
};

// --golden DIR: the golden must be there to compare with (or DIR must be a folder to bless into).
std::filesystem::path checked_golden_file(const RunArgs& args, const hil::harness::Scenario& scenario) {
  const std::filesystem::path dir = args.golden_dir;
  if (!std::filesystem::is_directory(dir)) throw hil::harness::UsageError("--golden: " + dir.string() + " is not a folder");
  const auto file = hil::harness::golden_file(dir, scenario.name);
  if (!args.bless && !std::filesystem::exists(file)) {
    throw hil::harness::UsageError("--golden: no golden of scenario '" + scenario.name + "' in " + dir.string() +
                                   " (" + file.filename().string() + "); make it with --bless");
  }
  return file;
}

// Evaluates the expectations on the finished summary ("expectations" in summary.json, junit.xml in the
// run's folder, one case per expectation) and compares the run's streams with the golden ("golden").
std::function<void(nlohmann::json&, const hil::harness::Receiver&, const std::filesystem::path&)> verdict_hook(
    const hil::harness::Scenario& scenario, const std::vector<hil::harness::Expectation>& expectations,
    const std::optional<std::filesystem::path>& golden, bool bless, Verdicts& verdicts) {
  return [&scenario, &expectations, golden, bless, &verdicts](nlohmann::json& summary, const hil::harness::Receiver& receiver,
                                                              const std::filesystem::path& folder) {
    if (!expectations.empty()) {
      verdicts.expectations = hil::harness::evaluate_expectations(expectations, summary, receiver);
      summary["expectations"] = hil::harness::expectations_json(verdicts.expectations);
      if (!folder.empty()) {
        hil::harness::JunitSuite suite{scenario.name, hil::harness::expectation_cases(scenario.name, verdicts.expectations)};
        hil::harness::write_junit(folder / "junit.xml", suite);
      }
    }
    if (!golden || folder.empty()) return;
    const nlohmann::json mine = hil::harness::golden_of_run(folder, summary);
    if (bless) {
      hil::harness::write_file_atomically(*golden, mine.dump(1) + "\n");
      verdicts.golden_report = "golden: written " + golden->string() + "\n";
      return;
    }
    const auto comparison = hil::harness::compare_with_golden(nlohmann::json::parse(hil::harness::read_file(*golden)), mine);
    summary["golden"] = comparison;
    summary["golden"]["file"] = golden->string();
    verdicts.golden = comparison;
    verdicts.golden_report = hil::harness::format_golden_comparison(comparison, *golden);
  };
}

// --twin DIR: summary.json gains `outcome`, the run classified against its golden twin (run into DIR
// first when DIR holds none); the hook runs after the verdicts' hook.
void add_outcome_hook(const RunArgs& args, const hil::harness::Scenario& scenario, hil::harness::RunOptions& options,
                      std::shared_ptr<nlohmann::json> outcome) {
  if (args.twin_dir.empty()) return;
  if (scenario.faults.empty()) throw hil::harness::UsageError("--twin: the scenario has no faults to classify (faults: or --fault)");
  auto twin = std::make_shared<hil::harness::RunOutputs>(hil::harness::ensure_golden_twin(scenario, args.twin_dir, options));
  auto before = options.on_summary;
  options.on_summary = [before, twin, outcome, &scenario, dir = std::filesystem::path(args.twin_dir)](
                           nlohmann::json& summary, const hil::harness::Receiver& receiver, const std::filesystem::path& folder) {
    if (before) before(summary, receiver, folder);
    if (folder.empty()) return;
    summary["outcome"] = hil::harness::outcome_of_run(summary, folder, *twin, dir, scenario);
    *outcome = summary["outcome"];
  };
}

std::string outcome_line(const nlohmann::json& o) {
  std::ostringstream line;
  line << "outcome: " << o.value("class", "") << " (" << o.value("reason", "") << ")";
  if (o.contains("detection_latency_s") && o["detection_latency_s"].is_number()) {
    line << "; detection latency " << o["detection_latency_s"].get<double>() << " s";
  }
  return line.str() + "\n";
}

// The scenario with the command line's --fault entries after the file's (OptionError: exit 2).
hil::harness::Scenario load_with_faults(const RunArgs& args) {
  hil::harness::Scenario scenario =
      hil::harness::load_scenario(args.scenario_file, profiles_or_default(args.profiles_dir), args.overrides);
  std::vector<hil::harness::ScenarioFault> faults;
  for (const auto& text : args.unit_faults) faults.push_back(hil::harness::parse_fault_option(text));
  hil::harness::add_faults(scenario, faults);
  return scenario;
}

int run(const RunArgs& args) {
  const hil::harness::Scenario scenario = load_with_faults(args);
  // A bad expectation is bad input, found before anything runs.
  const auto expectations = hil::harness::load_expectations(scenario);
  if (!args.rig_cache_dir.empty()) check_rig_cache(args.rig_cache_dir);
  std::optional<std::filesystem::path> golden;
  if (!args.golden_dir.empty()) golden = checked_golden_file(args, scenario);
  if (args.bless && !golden) throw hil::harness::UsageError("--bless: needs --golden DIR");
  hil::harness::RunOptions options = run_options(args, scenario);
  Verdicts verdicts;
  if (!expectations.empty() || golden) options.on_summary = verdict_hook(scenario, expectations, golden, args.bless, verdicts);
  auto outcome = std::make_shared<nlohmann::json>();
  add_outcome_hook(args, scenario, options, outcome);
  if (!args.quiet) options.progress = &std::cerr;
  try {
    // Ctrl-C ends the run at the end of its quantum, with everything so far written and the run marked.
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    const auto result = hil::harness::run_scenario(scenario, options);
    if (!args.quiet || result.interrupted) std::cout << result.table << "output: " << options.out_dir.string() << "\n";
    if (result.interrupted) return kExitInterrupted;
    const auto& e = verdicts.expectations;
    const bool failed = std::any_of(e.begin(), e.end(), [](const auto& v) { return !v.passed; });
    const bool golden_differs = verdicts.golden && !verdicts.golden->value("matches", false);
    // A failed verdict is always printed: the run ended fine, its verdict did not.
    if (!args.quiet || failed) std::cout << hil::harness::format_expectations(e);
    if (!args.quiet || golden_differs) std::cout << verdicts.golden_report;
    if (!args.quiet && !outcome->is_null()) std::cout << outcome_line(*outcome);
    if (!result.unconfirmed_faults.empty()) {
      for (const auto& line : result.unconfirmed_faults) std::cerr << "error: " << line << "\n";
      std::cerr << "error: faults not confirmed (summary.json status \"fault_not_confirmed\", fault_errors)\n";
      return kExitOtherError;
    }
    if (result.radio_accounting_failed) {
      std::cerr << "error: the receiver accepted other packets than the channel delivered intact "
                   "(summary.json radio_channel.accounting)\n";
    }
    return failed || golden_differs || result.radio_accounting_failed ? kExitCriteriaFailed : 0;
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
  run_parser->add_option("--seed", args->overrides.seed, "seed of every random draw, 0 to 2^64-1 (overrides the scenario's)");
  run_parser->add_option("--duration", args->overrides.duration_s, "virtual seconds to run, 0.001 to 86400 (overrides the scenario's)");
  run_parser->add_option("--transport", args->transport, "inproc | ipc | tcp")
      ->check(CLI::IsMember({"inproc", "ipc", "tcp"}));
  run_parser->add_option("--quantum-ms", args->overrides.quantum_ms,
                         "lockstep quantum in ms, 0.1 to 1000, a multiple of the analog step (overrides the scenario's)");
  run_parser->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  run_parser->add_option("--node-timeout-s", args->node_timeout_s, "wall seconds a node may take to answer a frame")
      ->check(CLI::Range(0.1, 3600.0));
  run_parser->add_option("--inject-node-fault", args->faults, "NODE:crash@S or NODE:hang@S (virtual seconds), for tests")
      ->allow_extra_args(false);  // one value each time, as --fault
  run_parser->add_option("--fault", args->unit_faults,
                         "KEY=VALUE,...: a fault of the unit, as a faults: entry (kind=sensor_stuck_at,target=gyro_y,"
                         "start_s=1.3,value=1.5); repeatable")
      ->allow_extra_args(false);  // one value each time: a --fault before SCENARIO does not take it
  run_parser->add_option("--node", args->node_commands,
                         "NAME=COMMAND: run node rig, device or firmware as COMMAND (split at spaces) instead of hil-NAME");
  run_parser->add_option("--firmware", args->firmware,
                         "PATH: run this firmware executable (another release, a branch's build) instead of hil-firmware");
  run_parser->add_option("--trace", args->trace_file,
                         "FILE.fst: the ADC's signals and the analog chains' voltages as an FST waveform (docs/waveforms.md)");
  run_parser->add_option("--trace-window", args->trace_window, "T1:T2: trace only virtual seconds T1 to T2 (default the whole run)");
  run_parser->add_option("--rig-cache", args->rig_cache_dir, "folder where servo trajectories are kept and reused across runs");
  run_parser->add_option("--golden", args->golden_dir, "compare the run's streams with DIR/<scenario>.json (exit 1 if they differ)");
  run_parser->add_option("--twin", args->twin_dir,
                         "DIR: classify the faulty run against its golden twin in DIR (run there first when DIR holds none)");
  run_parser->add_flag("--bless", args->bless, "with --golden: write the run's golden into DIR instead of comparing");
  run_parser->add_flag("--force", args->force, "replace the output folder if it exists");
  run_parser->add_flag("--quiet", args->quiet, "print nothing on success");
  run_parser->add_flag("--no-plots", args->no_plots,
                       "write no channels.svg, pose.svg or pose.png (every data file and the summary still)");
  return {run_parser, [args] { return run(*args); }};
}

}  // namespace hil::cli
