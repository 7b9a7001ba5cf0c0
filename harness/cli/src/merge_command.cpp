// `hil merge SPEC SHARD...`: the folders of a sharded campaign combined into one report (docs/campaigns.md).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hil/campaign/campaign.hpp"
#include "hil/campaign/campaign_report.hpp"
#include "hil/run/runner.hpp"

namespace hil::cli {
namespace {

struct MergeArgs {
  std::string spec_file, out_dir, profiles_dir;
  std::vector<std::string> shard_dirs;
  bool force = false;
};

int merge(const MergeArgs& args) {
  const auto spec = hil::harness::load_campaign_spec(args.spec_file, profiles_or_default(args.profiles_dir));
  if (args.out_dir.empty()) throw hil::harness::UsageError("--out: the merged campaign's folder is required");
  std::vector<std::filesystem::path> dirs(args.shard_dirs.begin(), args.shard_dirs.end());
  const auto outcome = hil::harness::merge_campaigns(spec, dirs, args.out_dir, args.force);
  std::cout << hil::harness::read_campaign_table(args.out_dir) << "output: " << args.out_dir << "\n";
  return outcome.passed ? 0 : kExitCriteriaFailed;
}

}  // namespace

Command add_merge_command(CLI::App& hil) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* p = hil.add_subcommand("merge", "combine the folders of a sharded campaign into one report");
  p->add_option("spec", args->spec_file, "the campaign spec the shards ran")->required();
  p->add_option("shards", args->shard_dirs, "the shards' campaign folders")->required();
  p->add_option("--out", args->out_dir, "folder of the merged report")->required();
  p->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  p->add_flag("--force", args->force, "replace --out if it exists");
  return {p, [args] { return merge(*args); }};
}

}  // namespace hil::cli
