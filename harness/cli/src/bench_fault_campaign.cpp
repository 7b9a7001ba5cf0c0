#include "bench_fault_campaign.hpp"

#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "hil/report/child_process.hpp"
#include "hil/report/file_io.hpp"
#include "hil/run/run_phases.hpp"

namespace hil::bench {
namespace {

using Clock = std::chrono::steady_clock;

// The campaign, its workers and their node processes.
double children_cpu_seconds() { return hil::harness::cpu_seconds_of(RUSAGE_CHILDREN); }

struct CampaignFigures {
  double wall_s = 0, cpu_s = 0;
  std::map<size_t, nlohmann::json> outcomes;  // trial -> its outcome, as results.jsonl has it
};

CampaignFigures run_campaign(const std::vector<std::string>& argv, const std::filesystem::path& out_dir) {
  CampaignFigures f;
  const double cpu0 = children_cpu_seconds();
  const auto start = Clock::now();
  // The campaign's own report goes to a log beside its folder, not between the benchmark's rows.
  hil::harness::ChildLimits limits;
  std::filesystem::create_directories(out_dir.parent_path());
  limits.output_file = out_dir.string() + ".log";
  hil::harness::ChildProcess child(argv, limits);
  // A campaign is long; a day bounds it without cutting a real one short.
  const auto status = child.wait_for(std::chrono::hours(24));
  if (!status) {
    child.kill_and_reap();
    throw std::runtime_error("benchmark: " + argv[1] + " " + argv[2] + " did not end within a day");
  }
  f.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  f.cpu_s = children_cpu_seconds() - cpu0;
  // 0: every criterion held; 1: one failed, which is a finding, not a failure of the benchmark.
  if (!WIFEXITED(*status) || WEXITSTATUS(*status) > 1) {
    const std::string said = hil::harness::read_file(limits.output_file);
    throw std::runtime_error("benchmark: hil campaign " + argv[2] + " " + hil::harness::describe_exit(*status) +
                             "; it printed:\n" + said.substr(said.size() > 4000 ? said.size() - 4000 : 0));
  }
  std::ifstream in(out_dir / "results.jsonl");
  if (!in) throw std::runtime_error("benchmark: cannot read " + (out_dir / "results.jsonl").string());
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto r = nlohmann::json::parse(line);
    f.outcomes[r.at("trial").get<size_t>()] = r.value("outcome", nlohmann::json());
  }
  return f;
}

// `hil campaign SPEC -j JOBS --out OUT --force [--shard SHARD]`, with the hil beside this executable.
std::vector<std::string> campaign_argv(const std::string& spec_file, const std::string& shard, int jobs,
                                       const std::filesystem::path& out) {
  std::error_code ec;
  const auto hil = (std::filesystem::read_symlink("/proc/self/exe", ec).parent_path() / "hil").string();
  std::vector<std::string> argv{hil, "campaign", spec_file, "-j", std::to_string(jobs), "--out", out.string(), "--force"};
  if (!shard.empty()) argv.insert(argv.end(), {"--shard", shard});
  return argv;
}

// The spec with `transport: inproc`, written into `dir` with its rows' scenarios made absolute; empty
// when the spec is inproc already.
std::string inproc_copy_of(const std::string& spec_file, const std::filesystem::path& dir) {
  YAML::Node spec = YAML::LoadFile(spec_file);
  if (!spec["transport"] || spec["transport"].as<std::string>() == "inproc") return "";
  spec["transport"] = "inproc";
  const auto spec_dir = std::filesystem::absolute(spec_file).parent_path();
  for (auto row : spec["rows"]) {
    if (row["scenario"]) row["scenario"] = (spec_dir / row["scenario"].as<std::string>()).lexically_normal().string();
  }
  YAML::Emitter out;
  out << spec;
  std::filesystem::create_directories(dir);
  const auto copy = dir / ("inproc-" + std::filesystem::path(spec_file).filename().string());
  hil::harness::write_file_atomically(copy, std::string(out.c_str()) + "\n");
  return copy.string();
}

}  // namespace

nlohmann::json campaign_rate_figures(const std::string& spec_file, const std::string& shard, int jobs,
                                     const std::filesystem::path& scratch) {
  const auto out = scratch / "campaign";
  const CampaignFigures f = run_campaign(campaign_argv(spec_file, shard, jobs, out), out);
  const double trials = static_cast<double>(f.outcomes.size());
  const std::ios_base::fmtflags flags = std::cout.flags();
  const std::streamsize precision = std::cout.precision();
  std::cout << "\ncampaign " << spec_file << (shard.empty() ? "" : ", shard " + shard) << ", -j" << jobs << "\n"
            << std::left << std::setw(10) << "trials" << std::right << std::setw(10) << "wall s" << std::setw(14)
            << "trials/s" << std::setw(14) << "cpu s/trial" << std::setw(22) << "1000 trials at this" << "\n"
            << std::left << std::setw(10) << f.outcomes.size() << std::right << std::fixed << std::setprecision(1)
            << std::setw(10) << f.wall_s << std::setw(14) << trials / f.wall_s << std::setprecision(3) << std::setw(14)
            << f.cpu_s / trials << std::setprecision(1) << std::setw(20) << 1000.0 * f.wall_s / trials << " s\n";
  std::cout.flags(flags);
  std::cout.precision(precision);
  return {{"spec", spec_file}, {"shard", shard}, {"jobs", jobs}, {"trials", f.outcomes.size()},
          {"wall_s", f.wall_s}, {"cpu_s", f.cpu_s}, {"trials_per_s", trials / f.wall_s}};
}

nlohmann::json fault_campaign_figures(const std::string& spec_file, const std::string& shard, int jobs,
                                      const std::filesystem::path& scratch) {
  // The naive baseline, the campaign's way, and the campaign's way with every node executed anew (what
  // the workers' fork servers save); then both ways with the spec in one process (its node crashes over
  // ipc), when it is not inproc already.
  struct Variant {
    std::string name, label;
    std::vector<std::string> flags;
    bool inproc = false;
  };
  const std::string inproc_spec = inproc_copy_of(spec_file, scratch);
  std::vector<Variant> variants = {
      {"per_trial_exec_nodes", "one per trial, nodes executed", {"--twin-per-trial", "--exec-nodes"}},
      {"per_trial", "one per trial (naive)", {"--twin-per-trial"}},
      {"shared", "one per seed, shared", {}},
      {"shared_exec_nodes", "shared, nodes executed", {"--exec-nodes"}},
      {"shared_prefix_reuse", "shared, prefix reuse", {"--prefix-reuse"}}};
  if (!inproc_spec.empty()) {
    variants.push_back({"per_trial_inproc", "one per trial, inproc", {"--twin-per-trial"}, true});
    variants.push_back({"shared_inproc", "shared, inproc", {}, true});
  }
  std::cout << "\nfault campaign " << spec_file << (shard.empty() ? "" : ", shard " + shard) << ", -j" << jobs << "\n"
            << std::left << std::setw(34) << "golden twins" << std::right << std::setw(10) << "trials" << std::setw(12)
            << "wall s" << std::setw(12) << "cpu s" << std::setw(14) << "cpu s/trial" << "\n";
  nlohmann::json figures = {{"spec", spec_file}, {"shard", shard}, {"jobs", jobs}};
  std::map<std::string, CampaignFigures> runs;
  for (const Variant& v : variants) {
    const auto out = scratch / ("faults-" + v.name);
    auto argv = campaign_argv(v.inproc ? inproc_spec : spec_file, shard, jobs, out);
    argv.insert(argv.end(), v.flags.begin(), v.flags.end());
    const CampaignFigures f = run_campaign(argv, out);
    const double trials = static_cast<double>(f.outcomes.size());
    std::cout << std::left << std::setw(34) << v.label << std::right << std::setw(10) << f.outcomes.size() << std::fixed
              << std::setprecision(1) << std::setw(12) << f.wall_s << std::setw(12) << f.cpu_s << std::setprecision(3)
              << std::setw(14) << f.cpu_s / trials << "\n";
    figures[v.name] = {{"trials", f.outcomes.size()}, {"wall_s", f.wall_s}, {"cpu_s", f.cpu_s}};
    runs[v.name] = f;
  }
  bool same = true;
  for (const auto& [name, f] : runs) same = same && f.outcomes == runs["shared"].outcomes;
  const double saving = runs["per_trial"].cpu_s / runs["shared"].cpu_s;
  const double fork_saving = runs["shared_exec_nodes"].cpu_s / runs["shared"].cpu_s;
  const double all_saving = runs["per_trial_exec_nodes"].cpu_s / runs["shared"].cpu_s;
  const double prefix_saving = runs["shared"].cpu_s / runs["shared_prefix_reuse"].cpu_s;
  const double naive_over_prefix = runs["per_trial"].cpu_s / runs["shared_prefix_reuse"].cpu_s;
  std::cout << "CPU seconds, naive / shared: " << std::setprecision(2) << saving << "x; nodes executed / from fork servers: "
            << fork_saving << "x; naive with nodes executed / shared: " << all_saving << "x; shared / prefix reuse: "
            << prefix_saving << "x; naive / prefix reuse: " << naive_over_prefix << "x";
  if (runs.count("shared_inproc")) {
    const double inproc_saving = runs["per_trial_inproc"].cpu_s / runs["shared_inproc"].cpu_s;
    const double naive_over_inproc = runs["per_trial"].cpu_s / runs["shared_inproc"].cpu_s;
    std::cout << "; inproc naive / shared: " << inproc_saving << "x; naive (spec's transport) / shared inproc: "
              << naive_over_inproc << "x";
    figures["cpu_ratio_inproc_naive_over_shared"] = inproc_saving;
    figures["cpu_ratio_naive_over_shared_inproc"] = naive_over_inproc;
  }
  std::cout << "; outcomes " << (same ? "identical" : "DIFFERENT") << " trial for trial\n";
  figures["cpu_ratio_shared_over_prefix_reuse"] = prefix_saving;
  figures["cpu_ratio_naive_over_prefix_reuse"] = naive_over_prefix;
  figures["cpu_ratio_naive_over_shared"] = saving;
  figures["cpu_ratio_exec_nodes_over_fork_servers"] = fork_saving;
  figures["cpu_ratio_naive_exec_nodes_over_shared"] = all_saving;
  figures["outcomes_identical"] = same;
  if (!same) throw std::runtime_error("benchmark: the campaigns gave different outcomes");
  return figures;
}

}  // namespace hil::bench
