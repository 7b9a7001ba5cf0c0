#include "hil/campaign/campaign.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "hil/campaign/campaign_report.hpp"
#include "hil/run/runner.hpp"
#include "hil/transport/link.hpp"
#include "hil/report/sha256.hpp"
#include "hil/run/yaml_fields.hpp"
#include "hil/report/file_io.hpp"

extern char** environ;

namespace hil::harness {
namespace {

using Clock = std::chrono::steady_clock;

hil::transport::Kind transport_of(const std::string& name) {
  return name == "ipc" ? hil::transport::Kind::ipc : name == "tcp" ? hil::transport::Kind::tcp : hil::transport::Kind::inproc;
}

// ---- results.jsonl: one JSON object per line, appended and flushed as each trial ends. ----

// Reads the complete lines; a last line without its newline (a kill while writing) is cut off the file.
std::vector<nlohmann::json> read_results(const std::filesystem::path& file, bool repair) {
  std::vector<nlohmann::json> results;
  if (!std::filesystem::exists(file)) return results;
  const std::string text = read_file(file);
  const size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  if (complete < text.size() && repair) std::filesystem::resize_file(file, complete);
  std::istringstream lines(text.substr(0, complete));
  std::string line;
  size_t number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      results.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::parse_error&) {
      throw std::runtime_error(file.string() + ":" + std::to_string(number) + ": not a result line");
    }
  }
  return results;
}

class ResultsLog {
 public:
  explicit ResultsLog(const std::filesystem::path& file) {
    fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open " + file.string());
  }
  ~ResultsLog() {
    if (fd_ >= 0) ::close(fd_);
  }
  ResultsLog(const ResultsLog&) = delete;
  ResultsLog& operator=(const ResultsLog&) = delete;
  // One whole line per write(2) on an O_APPEND file, then fdatasync: a trial is either on disk or not.
  void append(const nlohmann::json& result) {
    const std::string line = result.dump() + "\n";
    size_t done = 0;
    while (done < line.size()) {
      const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw std::runtime_error("cannot append to the results file");
      done += static_cast<size_t>(n);
    }
    ::fdatasync(fd_);
  }

 private:
  int fd_ = -1;
};

// ---- Worker processes: `hil campaign-worker SPEC`, trial indices in on stdin, result lines out on stdout. ----

struct Worker {
  pid_t pid = -1;
  int to_worker = -1, from_worker = -1;
  std::string buffer;
  std::optional<size_t> trial;  // the trial it is running
};

Worker spawn_worker(const std::filesystem::path& exe, const std::filesystem::path& spec,
                    const std::filesystem::path& profiles_dir) {
  int in_pipe[2], out_pipe[2];
  if (::pipe2(in_pipe, O_CLOEXEC) != 0 || ::pipe2(out_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_pipe[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  std::vector<std::string> args = {exe.string(), "campaign-worker", spec.string()};
  if (!profiles_dir.empty()) {
    args.push_back("--profiles");
    args.push_back(profiles_dir.string());
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Worker w;
  const int rc = posix_spawn(&w.pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(in_pipe[0]);
  ::close(out_pipe[1]);
  if (rc != 0) {
    ::close(in_pipe[1]);
    ::close(out_pipe[0]);
    throw std::runtime_error("cannot start the campaign worker " + exe.string());
  }
  w.to_worker = in_pipe[1];
  w.from_worker = out_pipe[0];
  return w;
}

void send_trial(Worker& w, size_t trial) {
  const std::string line = std::to_string(trial) + "\n";
  if (::write(w.to_worker, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    throw std::runtime_error("cannot send a trial to worker " + std::to_string(w.pid));
  }
  w.trial = trial;
}

void close_worker(Worker& w) {
  if (w.to_worker >= 0) ::close(w.to_worker);
  if (w.from_worker >= 0) ::close(w.from_worker);
  w.to_worker = w.from_worker = -1;
  if (w.pid > 0) {
    int status = 0;
    while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  w.pid = -1;
}

std::string describe_status(int status) {
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "exited with code " + std::to_string(WEXITSTATUS(status));
}

// ---- Progress: one redrawn line on a terminal, plain lines otherwise. ----

class Progress {
 public:
  Progress(size_t total, size_t already, bool bar) : total_(total), done_(already), start_done_(already), bar_(bar) {}
  void trial_done() {
    ++done_;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done_ - start_done_) / elapsed : 0;
    const double left = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0;
    char text[160];
    if (bar_) {
      const int width = 30, filled = total_ ? static_cast<int>(width * done_ / total_) : width;
      std::snprintf(text, sizeof text, "\r[%.*s%.*s] %zu/%zu trials, %.1f/s, %.0f s left ", filled,
                    "##############################", width - filled, "..............................", done_, total_,
                    rate, left);
      std::cerr << text << std::flush;
      if (done_ == total_) std::cerr << "\n";
      return;
    }
    // Plain lines: every 10 % and at the end, or at most every 10 s.
    const size_t step = std::max<size_t>(1, total_ / 10);
    if (done_ != total_ && done_ % step != 0 && Clock::now() - last_line_ < std::chrono::seconds(10)) return;
    last_line_ = Clock::now();
    std::snprintf(text, sizeof text, "campaign: %zu/%zu trials, %.1f/s, %.0f s left\n", done_, total_, rate, left);
    std::cerr << text << std::flush;
  }

 private:
  size_t total_, done_, start_done_;
  bool bar_;
  Clock::time_point start_ = Clock::now(), last_line_ = Clock::now();
};

volatile std::sig_atomic_t campaign_stop = 0;
void on_campaign_interrupt(int) { campaign_stop = 1; }

nlohmann::json campaign_identity(const CampaignSpec& spec, const Shard& shard) {
  return {{"campaign", spec.name},
          {"fingerprint", spec.fingerprint},
          {"seed", spec.seed},
          {"trials_per_row", spec.trials},
          {"rows", [&] {
             nlohmann::json rows = nlohmann::json::array();
             for (const auto& r : spec.rows) rows.push_back(r.name);
             return rows;
           }()},
          {"shard", {{"index", shard.index}, {"count", shard.count}}}};
}

}  // namespace

// ---- The spec. ----

CampaignSpec load_campaign_spec(const std::filesystem::path& file, const std::filesystem::path& profiles_dir) {
  const YAML::Node root = parse_file(file);
  Fields top(root, "", file);
  CampaignSpec spec;
  spec.file = file;
  spec.profiles_dir = profiles_dir;
  spec.name = top.required<std::string>("name");
  spec.title = top.optional<std::string>("title", spec.name);
  spec.seed = static_cast<uint64_t>(top.number("seed", 0, 9.0e15));
  spec.trials = static_cast<uint32_t>(top.number("trials", 1, 1e7));
  spec.transport = top.choice("transport", {"inproc", "ipc", "tcp"}, "inproc");
  spec.error_statistic = top.choice("error_statistic", {"max", "final"}, "max");
  const std::optional<double> duration_s =
      top.has("duration_s") ? std::optional<double>(top.number("duration_s", 1e-3, 86400)) : std::nullopt;
  Sha256 fingerprint;
  fingerprint.update(read_file(file));
  const YAML::Node rows = top.raw("rows");
  if (!rows || !rows.IsSequence() || rows.size() == 0) {
    top.fail(rows ? rows : root, "rows", "must be a list of rows (name, scenario, paper)");
  }
  std::set<std::string> names;
  for (size_t i = 0; i < rows.size(); ++i) {
    Fields r(rows[i], "rows[" + std::to_string(i) + "]", file);
    CampaignRow row;
    const YAML::Node name_at = r.raw("name");
    row.name = r.required<std::string>("name");
    if (!names.insert(row.name).second) r.fail(name_at, r.name("name"), "'" + row.name + "' is already a row");
    const YAML::Node scenario_at = r.raw("scenario");
    row.scenario_file = file.parent_path() / r.required<std::string>("scenario");
    if (const auto problem = not_a_regular_file(row.scenario_file); !problem.empty()) {
      r.fail(scenario_at, r.name("scenario"),
             problem == "does not exist" ? "no scenario file " + row.scenario_file.string() : row.scenario_file.string() + " " + problem);
    }
    row.scenario = load_scenario(row.scenario_file, profiles_dir);
    row.duration_s = duration_s;
    if (r.has("duration_s")) row.duration_s = r.number("duration_s", 1e-3, 86400);
    if (row.duration_s) row.scenario.duration_s = *row.duration_s;
    row.angle_error = r.choice("angle_error", {"geodesic", "pitch"}, "geodesic");
    if (r.has("paper")) {
      Fields p = r.child("paper");
      auto figure = [&](const char* key) {
        return p.has(key) ? std::optional<double>(p.number(key, 0, 1e6)) : std::nullopt;
      };
      row.paper.me_angle_deg = figure("me_angle_deg");
      row.paper.max_angle_deg = figure("max_angle_deg");
      row.paper.sd_angle_deg = figure("sd_angle_deg");
      row.paper.me_displacement_m = figure("me_displacement_m");
      row.paper.max_displacement_m = figure("max_displacement_m");
      row.paper.sd_displacement_m = figure("sd_displacement_m");
      p.finish();
    }
    r.finish();
    fingerprint.update(read_file(row.scenario_file));
    fingerprint.update(read_file(row.scenario.profile_file));
    if (!row.scenario.calibration_file.empty()) fingerprint.update(read_file(row.scenario.calibration_file));
    fingerprint.update(std::to_string(row.scenario.duration_s) + row.angle_error);
    spec.rows.push_back(std::move(row));
  }
  if (top.has("pass")) {
    const YAML::Node pass = top.raw("pass");
    if (!pass.IsSequence()) top.fail(pass, "pass", "must be a list of {row, statistic, below}");
    for (size_t i = 0; i < pass.size(); ++i) {
      Fields c(pass[i], "pass[" + std::to_string(i) + "]", file);
      PassCriterion criterion;
      const YAML::Node row_at = c.raw("row");
      criterion.row = c.required<std::string>("row");
      if (!names.count(criterion.row)) c.fail(row_at, c.name("row"), "no row named '" + criterion.row + "'");
      criterion.statistic = c.choice("statistic", {"me_angle_deg", "max_angle_deg", "sd_angle_deg", "me_displacement_m",
                                                   "max_displacement_m", "sd_displacement_m"});
      criterion.below = c.number("below", 0, 1e9);
      c.finish();
      spec.pass.push_back(criterion);
    }
  }
  top.finish();
  spec.fingerprint = fingerprint.hex();
  return spec;
}

uint64_t trial_seed(uint64_t campaign_seed, uint64_t trial_index) {
  // splitmix64 (Steele, Lea, Flood 2014) of the pair: well mixed, and the same on every machine.
  uint64_t z = campaign_seed + 0x9E3779B97F4A7C15ULL * (trial_index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

nlohmann::json run_trial(const CampaignSpec& spec, size_t trial_index) {
  const size_t row_index = trial_index / spec.trials;
  if (row_index >= spec.rows.size()) throw std::out_of_range("trial " + std::to_string(trial_index) + " is not in the campaign");
  const CampaignRow& row = spec.rows[row_index];
  const uint64_t seed = trial_seed(spec.seed, trial_index);
  nlohmann::json result = {{"trial", trial_index}, {"row", row.name}, {"seed", seed}};
  RunOptions options;
  options.transport = transport_of(spec.transport);
  options.scenario_file_label = row.scenario_file.filename().string();
  try {
    // Loaded again with the trial's seed: what the file draws while loading (a locomotion subject, the
    // VICON noise) must come from it too.
    Scenario scenario = load_scenario(row.scenario_file, spec.profiles_dir, seed);
    if (row.duration_s) scenario.duration_s = *row.duration_s;
    const RunResult run = run_scenario(scenario, options);
    const auto& s = run.summary;
    result["status"] = s.value("status", "unknown");
    result["device_time_s"] = s.value("device_time_s", 0.0);
    const auto& r = s["radio"];
    result["radio"] = {{"packets_sent", r.value("packets_sent", 0)},
                       {"packets_received", r.value("packets_received", 0)},
                       {"crc_rejected", r.value("crc_rejected", 0)},
                       {"sequence_gaps", r.value("sequence_gaps", 0)},
                       {"accounted", r.value("accounted", false)}};
    if (s.contains("pose") && !s["pose"].contains("error")) {
      const auto& pose = s["pose"];
      const std::string stat = spec.error_statistic;
      result["angle_error_deg"] = row.angle_error == "pitch" ? pose["pitch_error"][stat + "_deg"] : pose["angle_error"][stat + "_deg"];
      result["displacement_error_m"] = pose["displacement_error"][stat + "_m"];
      result["angle_error_max_deg"] = pose["angle_error"]["max_deg"];
      result["angle_error_final_deg"] = pose["angle_error"]["final_deg"];
      result["displacement_error_max_m"] = pose["displacement_error"]["max_m"];
      result["displacement_error_final_m"] = pose["displacement_error"]["final_m"];
      result["pitch_error_max_deg"] = pose["pitch_error"]["max_deg"];
      result["series"] = pose["series"];
    } else {
      result["status"] = "no_pose";
      result["error"] = s.contains("pose") ? s["pose"].value("error", "") : "no pose";
    }
  } catch (const std::exception& e) {
    result["status"] = "failed";
    result["error"] = e.what();
  }
  return result;
}

// ---- Shards. ----

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  size_t index = 0, count = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t used = 0;
    index = std::stoul(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("");
    count = std::stoul(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw UsageError("--shard: expected I/N with 0 <= I < N, got '" + text + "'");
  }
  if (count == 0 || index >= count) throw UsageError("--shard: expected I/N with 0 <= I < N, got '" + text + "'");
  return {index, count};
}

std::optional<Shard> shard_from_environment() {
  auto number = [](const char* name) -> std::optional<size_t> {
    const char* v = std::getenv(name);
    if (v == nullptr || *v == '\0') return std::nullopt;
    char* end = nullptr;
    const unsigned long long x = std::strtoull(v, &end, 10);
    if (*end != '\0') throw UsageError(std::string("environment ") + name + ": not a number: '" + v + "'");
    return static_cast<size_t>(x);
  };
  std::optional<size_t> index = number("SLURM_ARRAY_TASK_ID"), count = number("SLURM_ARRAY_TASK_COUNT");
  const char* source = "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT";
  if (!index) {
    index = number("JOB_COMPLETION_INDEX");
    count = number("HIL_SHARD_COUNT");
    source = "JOB_COMPLETION_INDEX/HIL_SHARD_COUNT";
  }
  if (!index) return std::nullopt;
  if (!count || *count == 0 || *index >= *count) {
    throw UsageError(std::string("environment ") + source + ": needs 0 <= index < count");
  }
  return Shard{*index, *count};
}

std::vector<size_t> trials_of_shard(size_t total, const Shard& shard) {
  std::vector<size_t> trials;
  for (size_t k = shard.index; k < total; k += shard.count) trials.push_back(k);
  return trials;
}

// ---- The campaign. ----

CampaignOutcome run_campaign(const CampaignSpec& spec, const CampaignOptions& options) {
  namespace fs = std::filesystem;
  const fs::path& dir = options.out_dir;
  const nlohmann::json identity = campaign_identity(spec, options.shard);
  if (fs::exists(dir)) {
    if (options.force) {
      fs::remove_all(dir);
    } else if (!options.resume) {
      throw UsageError("campaign folder " + dir.string() + " exists: pass --resume to continue it or --force to restart");
    } else {
      const auto existing = nlohmann::json::parse(read_file(dir / "campaign.json"), nullptr, false);
      if (existing.is_discarded() || existing != identity) {
        throw UsageError("campaign folder " + dir.string() + " holds another campaign, spec version or shard; "
                         "--resume needs the same spec and --shard");
      }
    }
  }
  fs::create_directories(dir);
  if (!fs::exists(dir / "campaign.json")) write_file_atomically(dir / "campaign.json", identity.dump(2) + "\n");

  const fs::path results_file = dir / "results.jsonl";
  std::vector<nlohmann::json> results = read_results(results_file, true);
  std::set<size_t> done;
  for (const auto& r : results) done.insert(r.at("trial").get<size_t>());
  std::vector<size_t> pending;
  const auto mine = trials_of_shard(spec.total_trials(), options.shard);
  for (size_t k : mine) {
    if (!done.count(k)) pending.push_back(k);
  }
  CampaignOutcome outcome;
  outcome.trials_skipped = mine.size() - pending.size();
  if (outcome.trials_skipped > 0) {
    std::cerr << "campaign: resuming, " << outcome.trials_skipped << " of " << mine.size() << " trials already done\n";
  }

  const auto wall_start = Clock::now();
  campaign_stop = 0;
  struct sigaction action {}, previous_int {}, previous_term {};
  action.sa_handler = on_campaign_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);

  ResultsLog log(results_file);
  Progress progress(mine.size(), outcome.trials_skipped, options.progress_bar);
  std::vector<Worker> workers;
  size_t next = 0;
  auto record = [&](nlohmann::json result) {
    if (result.value("status", "") != "ok") ++outcome.trials_failed;
    log.append(result);
    results.push_back(std::move(result));
    ++outcome.trials_run;
    progress.trial_done();
  };
  try {
    const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(pending.size())));
    for (int j = 0; j < jobs && !pending.empty(); ++j) workers.push_back(spawn_worker(options.worker_executable, spec.file, options.profiles_dir));
    for (auto& w : workers) {
      if (next < pending.size()) send_trial(w, pending[next++]);
    }
    while (true) {
      std::vector<pollfd> fds;
      std::vector<Worker*> owners;
      for (auto& w : workers) {
        if (w.trial) {
          fds.push_back({w.from_worker, POLLIN, 0});
          owners.push_back(&w);
        }
      }
      if (fds.empty()) break;
      const int n = ::poll(fds.data(), fds.size(), 200);
      if (n < 0 && errno != EINTR) throw std::runtime_error("poll failed");
      for (size_t i = 0; n > 0 && i < fds.size(); ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        Worker& w = *owners[i];
        char chunk[65536];
        const ssize_t got = ::read(w.from_worker, chunk, sizeof chunk);
        if (got > 0) {
          w.buffer.append(chunk, static_cast<size_t>(got));
          const auto newline = w.buffer.find('\n');
          if (newline == std::string::npos) continue;
          nlohmann::json result = nlohmann::json::parse(w.buffer.substr(0, newline));
          w.buffer.erase(0, newline + 1);
          w.trial.reset();
          record(std::move(result));
          if (!campaign_stop && next < pending.size()) send_trial(w, pending[next++]);
          continue;
        }
        // The worker died during a trial (a firmware assertion ends an in-process run's process): the
        // trial is recorded as crashed, and a fresh worker takes the next one.
        const size_t trial = *w.trial;
        int status = 0;
        ::close(w.to_worker);
        ::close(w.from_worker);
        w.to_worker = w.from_worker = -1;
        while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
        }
        w.pid = -1;
        w.trial.reset();
        w.buffer.clear();
        nlohmann::json crashed = {{"trial", trial},
                                  {"row", spec.rows[trial / spec.trials].name},
                                  {"seed", trial_seed(spec.seed, trial)},
                                  {"status", "crashed"},
                                  {"error", "worker " + describe_status(status)}};
        record(std::move(crashed));
        if (!campaign_stop && next < pending.size()) {
          w = spawn_worker(options.worker_executable, spec.file, options.profiles_dir);
          send_trial(w, pending[next++]);
        }
      }
    }
  } catch (...) {
    for (auto& w : workers) {
      if (w.pid > 0) ::kill(w.pid, SIGKILL);
      close_worker(w);
    }
    sigaction(SIGINT, &previous_int, nullptr);
    sigaction(SIGTERM, &previous_term, nullptr);
    throw;
  }
  for (auto& w : workers) close_worker(w);
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
  outcome.interrupted = campaign_stop != 0 && next < pending.size();
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();

  ReportTiming timing;
  timing.wall_s = wall_s;
  timing.trials_run = outcome.trials_run;
  timing.jobs = options.jobs;
  rusage children{};
  if (::getrusage(RUSAGE_CHILDREN, &children) == 0) timing.worker_peak_rss_kb = children.ru_maxrss;
  outcome.passed = write_campaign_report(spec, results, mine, dir, timing, outcome.interrupted);
  return outcome;
}

int campaign_worker(const CampaignSpec& spec) {
  // The parent decides when to stop: a Ctrl-C reaches the whole process group, and the trial under way
  // must still end and be reported.
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, SIG_IGN);
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.empty()) continue;
    const size_t trial = std::stoul(line);
    const nlohmann::json result = run_trial(spec, trial);
    std::cout << result.dump() << "\n" << std::flush;
  }
  return 0;
}

CampaignOutcome merge_campaigns(const CampaignSpec& spec, const std::vector<std::filesystem::path>& shard_dirs,
                                const std::filesystem::path& out_dir, bool force) {
  namespace fs = std::filesystem;
  if (fs::exists(out_dir)) {
    if (!force) throw UsageError("output folder " + out_dir.string() + " exists: choose another --out or pass --force");
    fs::remove_all(out_dir);
  }
  std::map<size_t, nlohmann::json> by_trial;
  size_t duplicates = 0;
  for (const auto& d : shard_dirs) {
    const auto identity = nlohmann::json::parse(read_file(d / "campaign.json"), nullptr, false);
    if (identity.is_discarded() || identity.value("fingerprint", "") != spec.fingerprint) {
      throw UsageError(d.string() + ": not a shard of this campaign (another spec, or a changed scenario or profile)");
    }
    for (auto& r : read_results(d / "results.jsonl", false)) {
      const size_t k = r.at("trial").get<size_t>();
      auto [it, inserted] = by_trial.emplace(k, r);
      if (inserted) continue;
      if (it->second != r) throw UsageError("trial " + std::to_string(k) + " has two different results in the shards");
      ++duplicates;
    }
  }
  fs::create_directories(out_dir);
  write_file_atomically(out_dir / "campaign.json", campaign_identity(spec, Shard{}).dump(2) + "\n");
  std::vector<nlohmann::json> results;
  {
    ResultsLog log(out_dir / "results.jsonl");
    for (auto& [k, r] : by_trial) {
      log.append(r);
      results.push_back(r);
    }
  }
  std::vector<size_t> all(spec.total_trials());
  for (size_t k = 0; k < all.size(); ++k) all[k] = k;
  CampaignOutcome outcome;
  outcome.trials_skipped = duplicates;
  ReportTiming timing;
  outcome.passed = write_campaign_report(spec, results, all, out_dir, timing, false);
  return outcome;
}

}  // namespace hil::harness
