// `hil characterize`: the bench characterisation of the chains (docs/characterization.md). The folder is
// written under a temporary name and renamed when complete, as `hil run` does.
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "hil/analysis/characterize.hpp"
#include "hil/report/output_folder.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::cli {
namespace {

namespace fs = std::filesystem;

struct CharacterizeArgs {
  std::string profile = "paper", out_dir, channels, profiles_dir;
  std::string seed = "1";  // as typed, checked as a scenario's seed
  std::optional<double> allan_duration_s;
  bool force = false;
};

// A name is looked up among the named profiles; anything with a slash or ending in .yaml is a path.
hil::v1::DeviceProfile load_named_profile(const CharacterizeArgs& args) {
  const bool is_path = args.profile.find('/') != std::string::npos || args.profile.ends_with(".yaml");
  const fs::path profile_file = is_path ? fs::path(args.profile) : profiles_or_default(args.profiles_dir) / (args.profile + ".yaml");
  if (!fs::exists(profile_file)) {
    throw hil::harness::UsageError("--profile: no profile '" + args.profile + "' (looked for " + profile_file.string() + ")");
  }
  return hil::harness::load_profile(profile_file);
}

hil::harness::CharacterizeOptions characterize_options(const CharacterizeArgs& args) {
  hil::harness::CharacterizeOptions options;
  options.seed = hil::harness::parse_seed_option("--seed", args.seed);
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
  return options;
}

int characterize(const CharacterizeArgs& args) {
  const hil::v1::DeviceProfile profile = load_named_profile(args);
  hil::harness::CharacterizeOptions options = characterize_options(args);
  const fs::path final_dir =
      args.out_dir.empty() ? fs::path("runs") / ("characterize-" + profile.name()) : fs::path(args.out_dir);
  hil::harness::OutputFolder folder(final_dir, args.force);
  options.out_dir = folder.partial_dir();
  const auto result = hil::harness::characterize(profile, options);
  folder.commit();
  std::cout << hil::harness::characterization_table(result) << "output: " << final_dir.string() << "\n";
  return 0;
}

}  // namespace

Command add_characterize_command(CLI::App& hil) {
  auto args = std::make_shared<CharacterizeArgs>();
  CLI::App* p = hil.add_subcommand(
      "characterize", "bench characterisation of the analog chains: Bode sweep, static transfer, noise, Allan deviation");
  p->add_option("--profile", args->profile, "device profile: a name (ideal, paper, worn) or a path (default paper)");
  p->add_option("--out", args->out_dir, "output folder (default runs/characterize-<profile>)");
  p->add_option("--seed", args->seed, "seed of the sensors' errors and of the noise (default 1)");
  p->add_option("--channels", args->channels, "channels to characterise, e.g. gyro_x,acc_z (default all 7)");
  p->add_option("--allan-duration", args->allan_duration_s, "virtual seconds of the static record (default 600)");
  p->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  p->add_flag("--force", args->force, "replace the output folder if it exists");
  return {p, [args] { return characterize(*args); }};
}

}  // namespace hil::cli
