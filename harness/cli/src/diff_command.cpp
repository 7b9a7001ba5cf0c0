// `hil diff RUN_A RUN_B`: two run folders compared stream by stream down to the first divergence
// (README, docs/testing.md "Golden runs and the first divergence").
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hil/regression/streams.hpp"
#include "hil/report/file_io.hpp"
#include "hil/run/runner.hpp"

namespace hil::cli {
namespace {

struct DiffArgs {
  std::string run_a, run_b, out_file;
  std::vector<std::string> tolerances;  // STREAM=X
};

const std::vector<std::string> kStreams = {"radio", "scans", "status", "acks", "truth", "pose"};

std::map<std::string, double> parse_tolerances(const std::vector<std::string>& specs) {
  std::map<std::string, double> out;
  for (const auto& spec : specs) {
    const auto eq = spec.find('=');
    const std::string name = spec.substr(0, eq);
    if (eq == std::string::npos || std::find(kStreams.begin(), kStreams.end(), name) == kStreams.end()) {
      throw hil::harness::UsageError("--tolerance: expected STREAM=X with STREAM one of radio, scans, status, acks, truth, pose, got '" + spec + "'");
    }
    char* end = nullptr;
    const std::string value = spec.substr(eq + 1);
    const double x = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !(x >= 0) || !std::isfinite(x)) {
      throw hil::harness::UsageError("--tolerance " + name + ": must be a number >= 0, got '" + value + "'");
    }
    out[name] = x;
  }
  return out;
}

int diff(const DiffArgs& args) {
  const auto tolerances = parse_tolerances(args.tolerances);
  for (const auto& dir : {args.run_a, args.run_b}) {
    if (!std::filesystem::is_regular_file(std::filesystem::path(dir) / "summary.json")) {
      throw hil::harness::UsageError(dir + " is not a run folder (no summary.json)");
    }
  }
  const auto diffs = hil::harness::diff_streams(hil::harness::read_run_streams(args.run_a),
                                                hil::harness::read_run_streams(args.run_b), tolerances);
  std::cout << "A: " << args.run_a << "\nB: " << args.run_b << "\n" << hil::harness::format_diff(diffs);
  if (!args.out_file.empty()) {
    hil::harness::write_file_atomically(args.out_file, nlohmann::json{{"a", args.run_a}, {"b", args.run_b},
                                                                      {"tolerances", tolerances},
                                                                      {"streams", hil::harness::diff_json(diffs)}}
                                                               .dump(2) + "\n");
  }
  for (const auto& d : diffs) {
    if (d.differs()) return kExitCriteriaFailed;
  }
  return 0;
}

}  // namespace

Command add_diff_command(CLI::App& hil) {
  auto args = std::make_shared<DiffArgs>();
  CLI::App* parser = hil.add_subcommand("diff", "compare two run folders stream by stream: the first divergence and a summary");
  parser->add_option("run_a", args->run_a, "run folder A")->required();
  parser->add_option("run_b", args->run_b, "run folder B")->required();
  parser->add_option("--tolerance", args->tolerances, "STREAM=X: values of STREAM (truth, pose, ...) within X are the same");
  parser->add_option("--out", args->out_file, "also write the report as JSON to this file");
  return {parser, [args] { return diff(*args); }};
}

}  // namespace hil::cli
