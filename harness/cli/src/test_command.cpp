// `hil test [SUITE.yaml | DIR | SCENARIO.yaml]...`: a regression suite, each scenario a `hil run` of its
// own, in parallel (README, docs/testing.md "Regression suites").
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "hil/regression/suite.hpp"
#include "hil/run/runner.hpp"

namespace hil::cli {
namespace {

struct TestArgs {
  std::vector<std::string> inputs;
  std::string out_dir = "runs/test", profiles_dir, transport, firmware, baseline_firmware;
  unsigned jobs = 0;  // 0: the machine's cores
  double timeout_s = 600;
  bool force = false, quiet = false;
};

void on_interrupt(int) { hil::harness::request_suite_stop(); }

std::filesystem::path own_executable() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the hil executable (/proc/self/exe): " + ec.message());
  return exe;
}

int test(const TestArgs& args) {
  std::vector<std::filesystem::path> inputs(args.inputs.begin(), args.inputs.end());
  for (const auto& [option, file] : {std::pair{"--firmware", args.firmware}, std::pair{"--baseline-firmware", args.baseline_firmware}}) {
    if (file.empty()) continue;
    if (::access(file.c_str(), X_OK) != 0) throw hil::harness::UsageError(std::string(option) + ": " + file + " is not an executable");
  }
  if (!args.baseline_firmware.empty() && args.transport == "inproc") {
    throw hil::harness::UsageError("--baseline-firmware: a firmware of its own runs as a process (--transport ipc or tcp)");
  }
  const auto suite = hil::harness::load_suite(inputs, profiles_or_default(args.profiles_dir));
  hil::harness::SuiteOptions options;
  options.hil = own_executable();
  options.out_dir = args.out_dir;
  options.force = args.force;
  options.jobs = args.jobs > 0 ? args.jobs : std::max(1u, std::thread::hardware_concurrency());
  options.timeout_s = args.timeout_s;
  if (!args.transport.empty()) options.run_arguments = {"--transport", args.transport};
  if (!args.profiles_dir.empty()) {
    options.run_arguments.push_back("--profiles");
    options.run_arguments.push_back(std::filesystem::absolute(args.profiles_dir).string());
  }
  options.baseline_run_arguments = options.run_arguments;
  if (!args.firmware.empty()) options.run_arguments.insert(options.run_arguments.end(), {"--firmware", args.firmware});
  if (!args.baseline_firmware.empty()) {
    options.baseline_run_arguments.insert(options.baseline_run_arguments.end(), {"--firmware", args.baseline_firmware});
  } else {
    options.baseline_run_arguments.clear();
  }
  if (!args.quiet) {
    options.progress = [](const std::string& line) { std::cout << line << std::endl; };
    std::cout << "suite " << suite.name << ": " << suite.scenarios.size() << " scenarios, " << options.jobs
              << " at a time" << std::endl;
  }
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto result = hil::harness::run_suite(suite, options);
  size_t passed = 0;
  for (const auto& o : result.outcomes) passed += o.result == "passed" ? 1 : 0;
  std::cout << passed << " of " << result.outcomes.size() << " scenarios passed; junit.xml, summary.md and suite.json in "
            << args.out_dir << "\n";
  return result.exit_code;
}

}  // namespace

Command add_test_command(CLI::App& hil) {
  auto args = std::make_shared<TestArgs>();
  CLI::App* parser = hil.add_subcommand("test", "run a regression suite: scenarios with expectations, in parallel");
  parser->add_option("inputs", args->inputs, "suite files, folders of scenarios (every *.yaml) or scenario files")->required();
  parser->add_option("-j,--jobs", args->jobs, "scenarios run at once (default: the number of cores)")->check(CLI::Range(1u, 256u));
  parser->add_option("--out", args->out_dir, "the suite's folder (default runs/test)");
  parser->add_option("--transport", args->transport, "inproc | ipc | tcp, for every run")->check(CLI::IsMember({"inproc", "ipc", "tcp"}));
  parser->add_option("--timeout-s", args->timeout_s, "wall seconds one scenario may take before it is killed")->check(CLI::Range(1.0, 86400.0));
  parser->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  parser->add_option("--firmware", args->firmware, "the firmware executable under test (default build/bin/hil-firmware)");
  parser->add_option("--baseline-firmware", args->baseline_firmware,
                     "run the suite again with this firmware and report per scenario where the two differ");
  parser->add_flag("--force", args->force, "replace the suite's folder if it exists");
  parser->add_flag("--quiet", args->quiet, "print only the final line");
  return {parser, [args] { return test(*args); }};
}

}  // namespace hil::cli
