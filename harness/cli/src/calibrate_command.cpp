// `hil calibrate`: the paper's calibration procedures through the whole loop (docs/reconstruction.md).
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "hil/calibrate/calibrate.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::cli {
namespace {

struct CalibrateArgs {
  std::string faces = "scenarios/calibration_static_faces.yaml", rates = "scenarios/calibration_constant_rates.yaml",
              oven = "scenarios/calibration_oven.yaml", out_dir, profiles_dir;
  std::optional<std::string> seed;  // as typed, checked as a scenario's seed
  bool no_oven = false, force = false;
};

int calibrate(const CalibrateArgs& args) {
  hil::harness::CalibrateOptions options;
  options.faces_scenario = args.faces;
  options.rates_scenario = args.rates;
  if (!args.no_oven) options.oven_scenario = args.oven;
  options.profiles_dir = profiles_or_default(args.profiles_dir);
  if (args.seed) options.seed = hil::harness::parse_seed_option("--seed", *args.seed);
  options.force = args.force;
  for (const auto& f : {options.faces_scenario, options.rates_scenario, options.oven_scenario}) {
    if (!f.empty() && !std::filesystem::exists(f)) throw hil::harness::UsageError("no scenario file " + f.string());
  }
  options.out_dir = args.out_dir.empty()
                        ? std::filesystem::path("runs") /
                              ("calibration-seed" + (options.seed ? std::to_string(*options.seed) : std::string("1")))
                        : std::filesystem::path(args.out_dir);
  const auto outcome = hil::harness::run_calibration(options);
  std::cout << outcome.table << "output: " << options.out_dir.string() << " (calibration.json, nvm.bin)\n";
  return 0;
}

}  // namespace

Command add_calibrate_command(CLI::App& hil) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* p = hil.add_subcommand(
      "calibrate", "the paper's calibration through the whole loop: static faces, constant rates, oven → calibration.json, nvm.bin");
  p->add_option("--faces", args->faces, "static-faces scenario (default scenarios/calibration_static_faces.yaml)");
  p->add_option("--rates", args->rates, "constant-rates scenario (default scenarios/calibration_constant_rates.yaml)");
  p->add_option("--oven", args->oven, "oven scenario for the thermal table (default scenarios/calibration_oven.yaml)");
  p->add_flag("--no-oven", args->no_oven, "compile no thermal table: keep the one the faces and rates scenarios run with");
  p->add_option("--seed", args->seed, "the unit's seed (overrides the scenarios')");
  p->add_option("--out", args->out_dir, "output folder (default runs/calibration-seed<N>)");
  p->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  p->add_flag("--force", args->force, "replace the output folder if it exists");
  return {p, [args] { return calibrate(*args); }};
}

}  // namespace hil::cli
