// `hil campaign SPEC`: the trials of a campaign spec in parallel worker processes (docs/campaigns.md), and
// `hil campaign-worker`, the worker it starts: trial indices on stdin, one result line each on stdout.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "hil/campaign/campaign.hpp"
#include "hil/campaign/campaign_report.hpp"

namespace hil::cli {
namespace {

struct CampaignArgs {
  std::string spec_file, out_dir, shard, profiles_dir, fingerprint;
  int jobs = 1;
  bool resume = false, force = false, twin_per_trial = false, exec_nodes = false, prefix_reuse = false;
};

hil::harness::CampaignOptions campaign_options(const CampaignArgs& args, const hil::harness::CampaignSpec& spec) {
  hil::harness::CampaignOptions options;
  options.out_dir = args.out_dir.empty() ? std::filesystem::path("runs") / ("campaign-" + spec.name)
                                         : std::filesystem::path(args.out_dir);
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
  options.twins = args.twin_per_trial ? hil::harness::Twins::per_trial : hil::harness::Twins::shared;
  options.exec_nodes = args.exec_nodes;
  options.prefix_reuse = args.prefix_reuse;
  return options;
}

int campaign(const CampaignArgs& args) {
  const auto spec = hil::harness::load_campaign_spec(args.spec_file, profiles_or_default(args.profiles_dir));
  const auto options = campaign_options(args, spec);
  const auto outcome = hil::harness::run_campaign(spec, options);
  std::cout << hil::harness::read_campaign_table(options.out_dir) << "output: " << options.out_dir.string() << "\n";
  if (outcome.interrupted) return kExitInterrupted;
  return outcome.passed ? 0 : kExitCriteriaFailed;
}

}  // namespace

Command add_campaign_command(CLI::App& hil) {
  auto args = std::make_shared<CampaignArgs>();
  CLI::App* p = hil.add_subcommand("campaign", "run the seeded trials of a campaign spec in parallel, resumable");
  p->add_option("spec", args->spec_file, "campaign spec (scenarios/campaigns/*.yaml)")->required();
  p->add_option("--out", args->out_dir, "campaign folder (default runs/campaign-<name>)");
  p->add_option("-j,--jobs", args->jobs, "worker processes (default 1)")->check(CLI::Range(1, 256));
  p->add_option("--shard", args->shard,
                "I/N: run only trials k with k mod N = I (default: from SLURM_ARRAY_TASK_ID/COUNT or "
                "JOB_COMPLETION_INDEX with HIL_SHARD_COUNT)");
  p->add_option("--profiles", args->profiles_dir, "folder of named device profiles");
  p->add_flag("--resume", args->resume, "continue the campaign in --out: run only the trials it lacks");
  p->add_flag("--force", args->force, "discard the campaign folder if it exists and start again");
  p->add_flag("--twin-per-trial", args->twin_per_trial,
              "fault campaigns: every trial runs its own golden twin instead of sharing its seed's (the baseline "
              "of the sharing benchmark; the same outcomes)");
  p->add_flag("--exec-nodes", args->exec_nodes,
              "start every node process by exec instead of cloning it from a fork server per node program "
              "(the same bits, slower; docs/protocol.md)");
  p->add_flag("--prefix-reuse", args->prefix_reuse,
              "fault campaigns over ipc: the trials of a golden twin branch from one run of it at their faults "
              "instead of each running from t = 0 (the same outcomes; it pays for long trials, "
              "docs/fault-injection.md \"Prefix reuse\")");
  return {p, [args] { return campaign(*args); }};
}

Command add_campaign_worker_command(CLI::App& hil) {
  auto args = std::make_shared<CampaignArgs>();
  CLI::App* p = hil.add_subcommand("campaign-worker", "")->group("");  // hidden: started by `hil campaign`
  p->add_option("spec", args->spec_file)->required();
  p->add_option("--profiles", args->profiles_dir);
  p->add_option("--fingerprint", args->fingerprint);  // the parent's: refuse trials of a changed spec
  p->add_option("--out", args->out_dir);              // the campaign folder: a fault campaign's twins
  p->add_flag("--twin-per-trial", args->twin_per_trial);
  p->add_flag("--exec-nodes", args->exec_nodes);
  return {p, [args] {
            return hil::harness::campaign_worker(
                hil::harness::load_campaign_spec(args->spec_file, profiles_or_default(args->profiles_dir)),
                args->fingerprint, args->out_dir,
                args->twin_per_trial ? hil::harness::Twins::per_trial : hil::harness::Twins::shared, args->exec_nodes);
          }};
}

}  // namespace hil::cli
