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
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "campaign_files.hpp"
#include "fault_trial.hpp"
#include "trial_calibration.hpp"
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
    auto result = nlohmann::json::parse(line, nullptr, false);
    if (result.is_discarded() || !result.is_object() || !result.contains("trial") || !result["trial"].is_number_unsigned()) {
      throw std::runtime_error(file.string() + ":" + std::to_string(number) + ": not a result line");
    }
    results.push_back(std::move(result));
  }
  return results;
}

// Keeps the first result of each trial, in file order (two campaigns in one folder each appended one);
// returns how many lines it dropped.
size_t keep_first_of_each_trial(std::vector<nlohmann::json>& results) {
  std::set<size_t> seen;
  std::vector<nlohmann::json> kept;
  for (auto& r : results) {
    if (seen.insert(r["trial"].get<size_t>()).second) kept.push_back(std::move(r));
  }
  const size_t dropped = results.size() - kept.size();
  results = std::move(kept);
  return dropped;
}

std::string result_lines(const std::vector<nlohmann::json>& results) {
  std::string text;
  for (const auto& r : results) text += r.dump() + "\n";
  return text;
}

void report_duplicates(size_t dropped) {
  if (dropped == 0) return;
  std::cerr << "campaign: " << dropped << " duplicate result line" << (dropped == 1 ? "" : "s")
            << " dropped (the first result of each trial is kept)\n";
}

class ResultsLog {
 public:
  explicit ResultsLog(const std::filesystem::path& file) : file_(file) {
    fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) fail("opening", errno);
  }
  ~ResultsLog() {
    if (fd_ >= 0) ::close(fd_);
  }
  ResultsLog(const ResultsLog&) = delete;
  ResultsLog& operator=(const ResultsLog&) = delete;
  // One whole line per write(2) on an O_APPEND file, then fdatasync: a trial is either on disk or not
  // (a line cut short by a full disk is cut off again).
  void append(const nlohmann::json& result) {
    const std::string line = result.dump() + "\n";
    const off_t before = ::lseek(fd_, 0, SEEK_END);
    size_t done = 0;
    while (done < line.size()) {
      const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int error = n < 0 ? errno : ENOSPC;
        // Best effort: the error to report is the write's.
        [[maybe_unused]] const int cut = before >= 0 ? ::ftruncate(fd_, before) : 0;
        fail("appending to", error);
      }
      done += static_cast<size_t>(n);
    }
    if (::fdatasync(fd_) != 0) fail("syncing", errno);
  }
  void close() {
    const int fd = std::exchange(fd_, -1);
    if (fd >= 0 && ::close(fd) != 0) fail("closing", errno);
  }

 private:
  [[noreturn]] void fail(const char* step, int error) const {
    throw std::runtime_error(std::string(step) + " " + file_.string() + " failed: " + std::strerror(error));
  }
  std::filesystem::path file_;
  int fd_ = -1;
};

// ---- Worker processes: `hil campaign-worker SPEC`, trial indices in on stdin, result lines out on stdout. ----

struct Worker {
  pid_t pid = -1;
  int to_worker = -1, from_worker = -1;
  std::string buffer;
  std::vector<size_t> trials;  // the group it runs: its trials not yet reported
};

Worker spawn_worker(const std::filesystem::path& exe, const CampaignSpec& spec, const std::filesystem::path& profiles_dir,
                    const std::filesystem::path& campaign_dir, Twins twins, bool exec_nodes) {
  int in_pipe[2], out_pipe[2];
  if (::pipe2(in_pipe, O_CLOEXEC) != 0 || ::pipe2(out_pipe, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_pipe[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  std::vector<std::string> args = {exe.string(), "campaign-worker", spec.file.string(), "--fingerprint", spec.fingerprint,
                                   "--out", campaign_dir.string()};
  if (!profiles_dir.empty()) {
    args.push_back("--profiles");
    args.push_back(profiles_dir.string());
  }
  if (twins == Twins::per_trial) args.push_back("--twin-per-trial");
  if (exec_nodes) args.push_back("--exec-nodes");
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

void send_trials(Worker& w, const std::vector<size_t>& group) {
  std::string line;
  for (size_t k : group) line += (line.empty() ? "" : " ") + std::to_string(k);
  line += "\n";
  if (::write(w.to_worker, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    throw std::runtime_error("cannot send a trial to worker " + std::to_string(w.pid));
  }
  w.trials = group;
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

// Reaps a worker that died (a firmware assertion ends an in-process run's process) and returns its wait
// status; the caller reports its trials crashed and starts a fresh worker for the next ones.
int reap_dead_worker(Worker& w) {
  int status = 0;
  ::close(w.to_worker);
  ::close(w.from_worker);
  w.to_worker = w.from_worker = -1;
  while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
  }
  w.pid = -1;
  w.buffer.clear();
  return status;
}

// The result of a trial whose worker died while running it (`status`): "crashed".
nlohmann::json crashed_result(const CampaignSpec& spec, size_t trial, int status) {
  if (trial >= spec.total_trials()) return {{"twin", trial - spec.total_trials()}, {"status", "crashed"}, {"error", "worker " + describe_status(status)}};
  if (spec.faults) {
    // An in-process firmware that dies takes its worker with it: the trial's outcome is a crash.
    const std::string fault = trial_fault_text(*spec.faults, spec.seed, trial, trial % spec.trials);
    const std::string kind = fault.substr(5, fault.find(',') - 5);  // "kind=K,..."
    return {{"trial", trial},
            {"row", spec.rows[trial / spec.trials].name},
            {"seed", seed_of_trial(spec, trial)},
            {"status", "ok"},
            {"run_status", "failed"},
            {"fault", fault},
            {"fault_kind", kind},
            // Whether its row's own scenario crashes a node is not known without loading it: a worker
            // dies in an in-process trial, which such a row's is not.
            {"reproduce", reproduction_command(spec, trial, fault, trial_transport(spec, kind == "node_crash"))},
            {"outcome", {{"class", "crash"}, {"reason", "the worker running the trial " + describe_status(status)},
                         {"detection_latency_s", nullptr}, {"first_alarm", nullptr}}}};
  }
  return {{"trial", trial},
          {"row", spec.rows[trial / spec.trials].name},
          {"seed", trial_seed(spec.seed, trial)},
          {"status", "crashed"},
          {"error", "worker " + describe_status(status)}};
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
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& i : spec.inputs) inputs.push_back({{"field", i.field}, {"file", i.file.string()}, {"sha256", i.sha256}});
  return {{"campaign", spec.name},
          {"fingerprint", spec.fingerprint},
          {"inputs", inputs},
          {"seed", spec.seed},
          {"trials_per_row", spec.trials},
          {"rows", [&] {
             nlohmann::json rows = nlohmann::json::array();
             for (const auto& r : spec.rows) rows.push_back(r.name);
             return rows;
           }()},
          {"shard", {{"index", shard.index}, {"count", shard.count}}}};
}

// How the input files recorded in a folder differ from the spec's ("" when they do not), by field: the
// path may differ (another working folder), the bytes may not.
std::string inputs_difference(const nlohmann::json& was, const nlohmann::json& now) {
  std::map<std::string, std::string> before;
  for (const auto& i : was) before[i.value("field", "")] = i.value("sha256", "");
  for (const auto& i : now) {
    const std::string field = i["field"], file = i["file"];
    const auto it = before.find(field);
    if (it == before.end()) return "the campaign was started without " + field + " (" + file + ")";
    if (it->second != i["sha256"]) return file + " changed since the campaign started (" + field + ")";
    before.erase(it);
  }
  if (!before.empty()) return "the campaign was started with " + before.begin()->first + ", which the spec no longer has";
  return "";
}

// How a folder's campaign.json differs from this campaign ("" when it does not).
std::string identity_difference(const nlohmann::json& was, const nlohmann::json& now, bool compare_shard) {
  for (const std::string key : {"campaign", "seed", "trials_per_row", "rows", "shard"}) {
    if (key == "shard" && !compare_shard) continue;
    const auto recorded = was.value(key, nlohmann::json());
    if (recorded != now[key]) return "its " + key + " is " + recorded.dump() + ", the spec's " + now[key].dump();
  }
  if (was.contains("inputs")) {
    if (const std::string d = inputs_difference(was["inputs"], now["inputs"]); !d.empty()) return d;
  }
  if (was.value("fingerprint", "") != now["fingerprint"]) return "it holds another version of the spec (fingerprint)";
  return "";
}

// Refuses a folder whose campaign.json is not this campaign's, naming what differs.
void check_same_campaign(const std::filesystem::path& dir, const nlohmann::json& identity, bool compare_shard) {
  const auto file = dir / "campaign.json";
  if (!std::filesystem::exists(file)) throw UsageError(dir.string() + ": no campaign.json: not a campaign folder");
  const auto was = nlohmann::json::parse(read_file(file), nullptr, false);
  if (was.is_discarded() || !was.is_object()) throw UsageError(file.string() + ": not a campaign file (not JSON)");
  const std::string difference = identity_difference(was, identity, compare_shard);
  if (!difference.empty()) {
    throw UsageError("campaign folder " + dir.string() + ": " + difference +
                     "; --resume and merge need the same spec, input files and shard (--force starts again)");
  }
}

bool holds_nothing_but_the_lock(const std::filesystem::path& dir) {
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename() != kLockFileName) return false;
  }
  return true;
}

// Empties a folder we hold the lock of, all but the lock file (removing it would race with a next locker).
void clear_folder(const std::filesystem::path& dir) {
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().filename() != kLockFileName) std::filesystem::remove_all(entry.path());
  }
}

// Locks the campaign folder and makes it this campaign's: a new or empty one gets campaign.json, --force
// empties it, --resume checks it. Throws UsageError naming the folder when it may not be used.
std::unique_ptr<FolderLock> open_campaign_folder(const std::filesystem::path& dir, const nlohmann::json& identity,
                                                 const CampaignOptions& options) {
  if (std::filesystem::exists(dir) && !options.resume && !options.force) {
    if (const auto pid = FolderLock::holder(dir)) throw UsageError(FolderLock::in_use(dir, *pid));
    throw UsageError("campaign folder " + dir.string() + " exists: pass --resume to continue it or --force to restart");
  }
  const auto not_a_campaign_folder = [&dir] {
    return UsageError("cannot resume in " + dir.string() + ": it has no campaign.json, so it is not a campaign folder "
                      "(choose another --out, or --force to empty it)");
  };
  // Refused before the lock file is made: nothing is written into a folder that is not a campaign's.
  if (!options.force && std::filesystem::exists(dir) && !std::filesystem::exists(dir / "campaign.json") &&
      !holds_nothing_but_the_lock(dir)) {
    throw not_a_campaign_folder();
  }
  std::filesystem::create_directories(dir);
  auto lock = std::make_unique<FolderLock>(dir);
  if (options.force) clear_folder(dir);
  if (holds_nothing_but_the_lock(dir)) {
    write_file_atomically(dir / "campaign.json", identity.dump(2) + "\n");
    return lock;
  }
  if (!std::filesystem::exists(dir / "campaign.json")) throw not_a_campaign_folder();
  check_same_campaign(dir, identity, true);
  remove_staging_files(dir);
  return lock;
}

std::string sha256_of_file(const std::filesystem::path& file) {
  Sha256 hash;
  hash.update(read_file(file));
  return hash.hex();
}

// A name that becomes part of file names (the folder, the plots) and CSV fields: no separators, no quotes.
void check_name(Fields& f, const std::string& key, const std::string& value) {
  const bool plain = std::all_of(value.begin(), value.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
  if (!plain || value.empty() || value == "." || value == "..") {
    f.fail(f.raw(key), f.name(key), "must be letters, digits, '_', '-' or '.', got '" + value + "'");
  }
}

// Every file row `row`'s scenario reads (the loader's list), hashed.
void add_inputs(CampaignSpec& spec, size_t row, const Scenario& scenario) {
  for (const auto& f : scenario.input_files) {
    spec.inputs.push_back({"rows[" + std::to_string(row) + "]." + f.field, f.path, sha256_of_file(f.path)});
  }
}

std::string fingerprint_of(const CampaignSpec& spec) {
  Sha256 hash;
  for (const auto& i : spec.inputs) hash.update(i.field + " " + i.sha256 + "\n");
  for (const auto& r : spec.rows) hash.update(std::to_string(r.scenario.duration_s) + " " + r.angle_error + "\n");
  if (spec.displacement_candidates) hash.update("displacement_candidates\n");
  return hash.hex();
}

// The first file of the trial's freshly loaded scenario whose bytes are not the ones the spec hashed.
std::optional<std::string> changed_input(const CampaignSpec& spec, size_t row, const Scenario& scenario) {
  const std::string prefix = "rows[" + std::to_string(row) + "].";
  for (const auto& f : scenario.input_files) {
    const auto it = std::find_if(spec.inputs.begin(), spec.inputs.end(), [&](const auto& i) { return i.field == prefix + f.field; });
    if (it == spec.inputs.end() || it->sha256 != sha256_of_file(f.path)) {
      return f.path.string() + " changed during the campaign (" + prefix + f.field + ")";
    }
  }
  return std::nullopt;
}

// `faults:` of a fault campaign, checked against every row's scenario; an exhaustive list sets the trials.
void read_campaign_faults(Fields& top, CampaignSpec& spec) {
  for (const auto& row : spec.rows) {
    // A twin is the row's scenario at the seed, without faults: a calibrated unit would need its own.
    if (row.calibration) top.fail(top.raw("faults"), "faults", "a fault campaign's rows cannot calibrate their units (row " + row.name + ")");
    spec.faults = read_fault_space(top, row.scenario);
  }
  const YAML::Node at = top.raw("faults");
  if (spec.faults->exhaustive) {
    const uint64_t all = spec.faults->combinations.size() * uint64_t{spec.faults->seeds};
    if (spec.trials != 0 && spec.trials != all) {
      top.fail(top.raw("trials"), "trials", "an exhaustive fault list runs every combination on every seed: " +
                                                std::to_string(all) + " trials (leave trials out)");
    }
    if (all > 10'000'000) top.fail(at, "faults.exhaustive", "more than 10,000,000 trials");
    spec.trials = static_cast<uint32_t>(all);
  } else if (spec.faults->seeds > spec.trials) {
    top.fail(at["seeds"], "faults.seeds", "more seeds than trials per row (" + std::to_string(spec.trials) + ")");
  }
}

// A fault campaign's pass criterion: {kinds: K or PREFIX*, sdc_at_most: N} or {kinds: ..., coverage_at_least: X}.
PassCriterion read_fault_criterion(Fields& c, const CampaignSpec& spec) {
  PassCriterion criterion;
  criterion.line = c.line();
  const YAML::Node at = c.raw("kinds");
  criterion.kinds = c.required<std::string>("kinds");
  if (!spec.faults) c.fail(at, c.name("kinds"), "a criterion on fault kinds needs a faults: section");
  const std::string prefix = criterion.kinds.ends_with("*") ? criterion.kinds.substr(0, criterion.kinds.size() - 1) : "";
  bool matches = false;
  auto match = [&](const std::string& kind) {
    matches = matches || (criterion.kinds.ends_with("*") ? kind.rfind(prefix, 0) == 0 : kind == criterion.kinds);
  };
  for (const auto& e : spec.faults->entries) match(e.kind);
  if (!matches) c.fail(at, c.name("kinds"), "no fault kind of the campaign matches '" + criterion.kinds + "'");
  if (c.has("sdc_at_most") == c.has("coverage_at_least")) {
    c.fail(at, c.name("kinds"), "give one of sdc_at_most (a count) and coverage_at_least (0 to 1)");
  }
  if (c.has("sdc_at_most")) criterion.sdc_at_most = c.whole_number("sdc_at_most", 0, 1e9);
  if (c.has("coverage_at_least")) criterion.coverage_at_least = c.number("coverage_at_least", 0, 1);
  c.finish();
  return criterion;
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
  check_name(top, "name", spec.name);
  spec.title = top.optional<std::string>("title", spec.name);
  spec.seed = static_cast<uint64_t>(top.whole_number("seed", 0, 9.0e15));  // `seed: 2.5` is refused, not run as 2
  // An exhaustive fault list sets the trials itself (every combination on every seed).
  const bool exhaustive_faults = top.has("faults") && top.raw("faults").IsMap() && top.raw("faults")["exhaustive"];
  if (!exhaustive_faults || top.has("trials")) spec.trials = static_cast<uint32_t>(top.whole_number("trials", 1, 1e7));
  spec.transport = top.choice("transport", {"inproc", "ipc", "tcp"}, "inproc");
  spec.node_timeout_s = top.has("node_timeout_s") ? top.number("node_timeout_s", 0.1, 3600) : 10.0;
  spec.error_statistic = top.choice("error_statistic", {"max", "final"}, "max");
  spec.displacement_candidates = top.optional<bool>("displacement_candidates", false);
  const std::optional<double> duration_s =
      top.has("duration_s") ? std::optional<double>(top.number("duration_s", 1e-3, 86400)) : std::nullopt;
  spec.inputs.push_back({"spec", file, sha256_of_file(file)});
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
    check_name(r, "name", row.name);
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
    row.calibration = read_trial_calibration(r, file, profiles_dir, row.scenario);
    r.finish();
    add_inputs(spec, i, row.scenario);
    if (row.calibration) {
      const std::string at = "rows[" + std::to_string(i) + "].calibrate.";
      spec.inputs.push_back({at + "faces", row.calibration->faces_scenario, sha256_of_file(row.calibration->faces_scenario)});
      spec.inputs.push_back({at + "rates", row.calibration->rates_scenario, sha256_of_file(row.calibration->rates_scenario)});
    }
    spec.rows.push_back(std::move(row));
  }
  if (top.has("faults")) read_campaign_faults(top, spec);
  if (top.has("pass")) {
    const YAML::Node pass = top.raw("pass");
    if (!pass.IsSequence()) top.fail(pass, "pass", "must be a list of {row, statistic, below}");
    for (size_t i = 0; i < pass.size(); ++i) {
      Fields c(pass[i], "pass[" + std::to_string(i) + "]", file);
      if (c.has("kinds")) {
        spec.pass.push_back(read_fault_criterion(c, spec));
        continue;
      }
      if (spec.faults) c.fail(pass[i], c.name("kinds"), "a fault campaign's criteria are on fault kinds (kinds: ...)");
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
  spec.fingerprint = fingerprint_of(spec);
  return spec;
}

uint64_t seed_of_trial(const CampaignSpec& spec, size_t trial_index) {
  if (!spec.faults) return trial_seed(spec.seed, trial_index);
  const size_t row = trial_index / spec.trials, in_row = trial_index % spec.trials;
  return trial_seed(spec.seed, row * spec.trials + in_row % spec.faults->seeds);
}

uint64_t trial_seed(uint64_t campaign_seed, uint64_t trial_index) {
  // splitmix64 (Steele, Lea, Flood 2014) of the pair: well mixed, and the same on every machine.
  uint64_t z = campaign_seed + 0x9E3779B97F4A7C15ULL * (trial_index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

namespace {

// A trial's run options: the spec's transport and node timeout, and the worker's node starter (which
// an inproc run does not use: only its node-crash trials, over ipc, start processes).
RunOptions trial_options(const CampaignSpec& spec, NodeStarter* node_starter) {
  RunOptions options;
  options.node_starter = node_starter;
  options.plots = false;  // a trial's figures are in its result line; nothing draws its plots
  options.transport = transport_of(spec.transport);
  options.node_timeout_s = spec.node_timeout_s;
  return options;
}

// The head of trial k's result line: its index, row and seed.
nlohmann::json result_head(const CampaignSpec& spec, size_t trial_index) {
  const size_t row_index = trial_index / spec.trials;
  if (row_index >= spec.rows.size()) throw std::out_of_range("trial " + std::to_string(trial_index) + " is not in the campaign");
  return {{"trial", trial_index}, {"row", spec.rows[row_index].name}, {"seed", seed_of_trial(spec, trial_index)}};
}

// Trial k's scenario, loaded again with the trial's seed: what the file draws while loading (a locomotion
// subject, the VICON noise) must come from it too. nullopt when an input file changed (`result` says so).
std::optional<Scenario> load_trial_scenario(const CampaignSpec& spec, size_t trial_index, nlohmann::json& result) {
  const size_t row_index = trial_index / spec.trials;
  const CampaignRow& row = spec.rows[row_index];
  Scenario scenario = load_scenario(row.scenario_file, spec.profiles_dir, seed_of_trial(spec, trial_index));
  if (const auto changed = changed_input(spec, row_index, scenario)) {
    result["status"] = "input_changed";
    result["error"] = *changed;
    return std::nullopt;
  }
  if (row.duration_s) scenario.duration_s = *row.duration_s;
  if (spec.displacement_candidates) scenario.displacement_candidates = true;
  return scenario;
}

}  // namespace

nlohmann::json run_trial(const CampaignSpec& spec, size_t trial_index, const std::filesystem::path& campaign_dir,
                         Twins twins, NodeStarter* node_starter) {
  RunOptions options = trial_options(spec, node_starter);
  if (spec.faults && trial_index >= spec.total_trials() && trial_index < spec.total_trials() + spec.rows.size() * spec.faults->seeds) {
    return run_twin_task(spec, trial_index - spec.total_trials(), campaign_dir, options);
  }
  nlohmann::json result = result_head(spec, trial_index);
  const CampaignRow& row = spec.rows[trial_index / spec.trials];
  const uint64_t seed = seed_of_trial(spec, trial_index);
  options.scenario_file_label = row.scenario_file.filename().string();
  try {
    std::optional<Scenario> loaded = load_trial_scenario(spec, trial_index, result);
    if (!loaded) return result;
    Scenario& scenario = *loaded;
    struct RemovedAtExit {
      std::filesystem::path dir;
      ~RemovedAtExit() {
        std::error_code ignored;  // a temporary folder: nothing of the campaign's is lost if it stays
        if (!dir.empty()) std::filesystem::remove_all(dir, ignored);
      }
    } calibration_dir;
    if (row.calibration) calibration_dir.dir = calibrate_trial_unit(*row.calibration, spec.profiles_dir, seed, trial_index, scenario, result);
    if (spec.faults) {
      run_fault_trial(spec, trial_index, std::move(scenario), options, campaign_dir, twins, result);
      return result;
    }
    // A node crash of the row's own scenario needs the node in its own process (the same bits).
    options.transport = transport_of(trial_transport(spec, crashes_a_node(scenario)));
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
      if (pose.contains("displacement_candidates")) {
        for (const auto& [name, errors] : pose["displacement_candidates"].items()) {
          result["displacement_candidates_m"][name] = errors[stat + "_m"];
        }
      }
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

namespace {

// A worker's group of trials (one line of indices): the fault trials of one twin branch from one run of it
// (run_fault_trials_of_twin); every other trial runs alone. Each result line goes to `emit` as it is known.
void run_trial_group(const CampaignSpec& spec, const std::vector<size_t>& trials, const std::filesystem::path& campaign_dir,
                     NodeStarter* node_starter, const std::function<void(const nlohmann::json&)>& emit_now) {
  std::optional<nlohmann::json> held;  // the latest result line, emitted when the next one comes
  auto emit = [&](const nlohmann::json& result) {
    if (held) emit_now(*held);
    held = result;
  };
  std::vector<FaultTrial> prepared;
  RunOptions options = trial_options(spec, node_starter);
  for (size_t k : trials) {
    const bool fault_trial = spec.faults && k < spec.total_trials();
    if (!fault_trial || spec.rows[k / spec.trials].calibration) {
      emit(run_trial(spec, k, campaign_dir, Twins::shared, node_starter));
      continue;
    }
    nlohmann::json result = result_head(spec, k);
    options.scenario_file_label = spec.rows[k / spec.trials].scenario_file.filename().string();
    try {
      std::optional<Scenario> scenario = load_trial_scenario(spec, k, result);
      if (!scenario) {
        emit(result);
        continue;
      }
      prepared.push_back(prepare_fault_trial(spec, k, std::move(*scenario), options, campaign_dir, Twins::shared, result));
    } catch (const std::exception& e) {
      result["status"] = "failed";
      result["error"] = e.what();
      emit(result);
    }
  }
  // The pool's group is one twin's trials: they branch from one run of it.
  size_t branched = 0;
  if (!prepared.empty()) {
    options.scenario_file_label = prepared.front().options.scenario_file_label;
    branched = run_fault_trials_of_twin(std::move(prepared), options, emit);
  }
  const size_t shared_runs = branched > 0 ? 1 : 0;
  // The group's counts come before its last result line: the pool has read them when it sees the group done.
  emit_now({{"prefix_reuse", {{"trials_branched", branched}, {"shared_runs", shared_runs}}}});
  if (held) emit_now(*held);
}

}  // namespace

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

namespace {

// The pending tasks in the groups the workers are handed, in the order of their first task. With prefix
// reuse a fault campaign's trials of one golden twin go together, so that they branch from one run of it
// (docs/fault-injection.md, "Prefix reuse"): at most 25 a group, and enough groups to keep every worker
// busy. Every other task is a group of its own.
std::vector<std::vector<size_t>> group_tasks(const CampaignSpec& spec, const CampaignOptions& options,
                                             const std::vector<size_t>& pending) {
  std::vector<std::vector<size_t>> groups;
  const bool reuse = options.prefix_reuse && spec.faults && options.twins == Twins::shared && spec.transport == "ipc";
  std::map<size_t, std::vector<size_t>> by_twin;
  for (size_t k : pending) {
    if (reuse && k < spec.total_trials()) {
      by_twin[twin_number_of(spec, k)].push_back(k);
    } else {
      groups.push_back({k});
    }
  }
  const size_t jobs = static_cast<size_t>(std::max(1, options.jobs));
  for (const auto& [twin, trials] : by_twin) {
    const size_t size = std::max<size_t>(1, std::min<size_t>(25, (trials.size() + jobs - 1) / jobs));
    for (size_t i = 0; i < trials.size(); i += size) {
      groups.emplace_back(trials.begin() + static_cast<std::ptrdiff_t>(i),
                          trials.begin() + static_cast<std::ptrdiff_t>(std::min(trials.size(), i + size)));
    }
  }
  std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return groups;
}

// The worker pool over the pending tasks: each result is passed to `record` as it arrives. Stops handing
// out tasks on Ctrl-C or when a worker reports a changed input file (returned, "" when none).
struct PoolOutcome {
  bool all_handed_out = true;
  std::string input_changed;
  size_t trials_branched = 0, shared_runs = 0;  // the workers' prefix reuse (their "prefix_reuse" lines)
};

PoolOutcome run_pending(const CampaignSpec& spec, const CampaignOptions& options, const std::vector<size_t>& pending,
                        const std::function<void(nlohmann::json)>& record) {
  const std::vector<std::vector<size_t>> groups = group_tasks(spec, options, pending);
  std::vector<Worker> workers;
  PoolOutcome pool;
  size_t handed_out = 0;
  auto spawn = [&] { return spawn_worker(options.worker_executable, spec, options.profiles_dir, options.out_dir, options.twins,
                                    options.exec_nodes); };
  auto may_hand_out = [&] { return !campaign_stop && pool.input_changed.empty() && handed_out < groups.size(); };
  auto hand_out = [&](Worker& w) {
    if (may_hand_out()) send_trials(w, groups[handed_out++]);
  };
  try {
    const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(groups.size())));
    for (int j = 0; j < jobs && !groups.empty(); ++j) workers.push_back(spawn());
    for (auto& w : workers) hand_out(w);
    while (true) {
      std::vector<pollfd> fds;
      std::vector<Worker*> owners;
      for (auto& w : workers) {
        if (!w.trials.empty()) {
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
          for (auto newline = w.buffer.find('\n'); newline != std::string::npos; newline = w.buffer.find('\n')) {
            nlohmann::json result = nlohmann::json::parse(w.buffer.substr(0, newline));
            w.buffer.erase(0, newline + 1);
            if (result.contains("prefix_reuse")) {  // a group's counts, not a result
              pool.trials_branched += result["prefix_reuse"].value("trials_branched", size_t{0});
              pool.shared_runs += result["prefix_reuse"].value("shared_runs", size_t{0});
              continue;
            }
            // A twin task's line names its twin, not a trial: it is a group of one.
            const auto done = result.contains("trial") ? std::find(w.trials.begin(), w.trials.end(), result["trial"].get<size_t>())
                                                       : w.trials.begin();
            if (done != w.trials.end()) w.trials.erase(done);
            if (result.value("status", "") == "input_changed") {
              pool.input_changed = result.value("error", "an input file changed");  // not a result: never recorded
            } else {
              record(std::move(result));
            }
          }
          if (w.trials.empty()) hand_out(w);
          continue;
        }
        const int status = reap_dead_worker(w);
        for (size_t k : w.trials) record(crashed_result(spec, k, status));
        w.trials.clear();
        if (may_hand_out()) {
          w = spawn();
          hand_out(w);
        }
      }
    }
  } catch (...) {
    for (auto& w : workers) {
      if (w.pid > 0) ::kill(w.pid, SIGKILL);
      close_worker(w);
    }
    throw;
  }
  for (auto& w : workers) close_worker(w);
  pool.all_handed_out = handed_out == groups.size();
  return pool;
}

// A fault campaign's golden twins that the pending trials need and the folder lacks, each run once by the
// workers before the trials (which would otherwise each run their own).
void run_missing_twins(const CampaignSpec& spec, const CampaignOptions& options, const std::vector<size_t>& pending) {
  std::vector<size_t> tasks;
  for (size_t i : missing_twins(spec, pending, options.out_dir)) tasks.push_back(spec.total_trials() + i);
  if (tasks.empty()) return;
  std::cerr << "campaign: " << tasks.size() << " golden twin" << (tasks.size() == 1 ? "" : "s") << " first\n";
  run_pending(spec, options, tasks, [](const nlohmann::json& twin) {
    // Not fatal: a trial whose twin is missing runs it itself, and fails there if it fails again.
    if (twin.value("status", "") != "ok") std::cerr << "campaign: golden twin " << twin.dump() << "\n";
  });
}

// SIGINT and SIGTERM stop handing out trials while this lives.
class InterruptGuard {
 public:
  InterruptGuard() {
    campaign_stop = 0;
    struct sigaction action {};
    action.sa_handler = on_campaign_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction previous_int_ {}, previous_term_ {};
};

// The results already in the folder, one per trial; rewrites results.jsonl when it held duplicates.
std::vector<nlohmann::json> recorded_results(const std::filesystem::path& results_file, size_t& duplicates) {
  std::vector<nlohmann::json> results = read_results(results_file, true);
  duplicates = keep_first_of_each_trial(results);
  if (duplicates > 0) write_file_atomically(results_file, result_lines(results));
  report_duplicates(duplicates);
  return results;
}

}  // namespace

CampaignOutcome run_campaign(const CampaignSpec& spec, const CampaignOptions& options) {
  const std::filesystem::path& dir = options.out_dir;
  const auto lock = open_campaign_folder(dir, campaign_identity(spec, options.shard), options);
  const auto results_file = dir / "results.jsonl";
  ReportTiming timing;
  std::vector<nlohmann::json> results = recorded_results(results_file, timing.duplicates_dropped);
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
  PoolOutcome pool;
  {
    const InterruptGuard interrupts;
    if (spec.faults && options.twins == Twins::shared) run_missing_twins(spec, options, pending);
    ResultsLog log(results_file);
    Progress progress(mine.size(), outcome.trials_skipped, options.progress_bar);
    pool = run_pending(spec, options, pending, [&](nlohmann::json result) {
      if (result.value("status", "") != "ok") ++outcome.trials_failed;
      timing.device_s_run += result.value("device_time_s", 0.0);
      log.append(result);
      results.push_back(std::move(result));
      ++outcome.trials_run;
      progress.trial_done();
    });
    log.close();
    outcome.interrupted = campaign_stop != 0 && !pool.all_handed_out;
  }
  if (!pool.input_changed.empty()) {
    throw UsageError("campaign stopped: " + pool.input_changed + "; the trials recorded so far are kept, and --resume "
                     "refuses the folder until the file is restored (or --force starts again)");
  }
  std::error_code ignored;  // the fault trials' scratch folders, empty once every trial is classified
  std::filesystem::remove(dir / "trials-scratch", ignored);
  timing.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  timing.trials_run = outcome.trials_run;
  timing.jobs = options.jobs;
  timing.prefix_reuse = options.prefix_reuse;
  timing.trials_branched = pool.trials_branched;
  timing.shared_prefix_runs = pool.shared_runs;
  if (options.prefix_reuse) {
    std::cerr << "campaign: prefix reuse: " << pool.trials_branched << " of " << outcome.trials_run << " trials branched from "
              << pool.shared_runs << " shared run" << (pool.shared_runs == 1 ? "" : "s");
    if (!spec.faults) std::cerr << " (only a fault campaign's trials branch)";
    else if (spec.transport != "ipc") std::cerr << " (trials branch over ipc only; the spec's transport is " << spec.transport << ")";
    else if (options.twins != Twins::shared) std::cerr << " (not with --twin-per-trial)";
    std::cerr << "\n";
  }
  rusage children{};
  if (::getrusage(RUSAGE_CHILDREN, &children) == 0) timing.worker_peak_rss_kb = children.ru_maxrss;
  outcome.passed = write_campaign_report(spec, results, mine, dir, timing, outcome.interrupted);
  return outcome;
}

int campaign_worker(const CampaignSpec& spec, const std::string& expected_fingerprint,
                    const std::filesystem::path& campaign_dir, Twins twins, bool exec_nodes) {
  // The parent decides when to stop: a Ctrl-C reaches the whole process group, and the trial under way
  // must still end and be reported.
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, SIG_IGN);
  // A file edited between the parent's reading of the spec and ours: no trial of ours may count.
  const bool changed = !expected_fingerprint.empty() && expected_fingerprint != spec.fingerprint;
  // The worker's fork servers: one per node program, for all its trials (ended with the worker).
  NodeStarter node_starter;
  auto emit = [](const nlohmann::json& result) { std::cout << result.dump() << "\n" << std::flush; };
  std::string line;
  while (std::getline(std::cin, line)) {
    // A line is a group: one trial, or trials of one golden twin that branch from one run of it.
    std::vector<size_t> trials;
    std::istringstream indices(line);
    for (size_t k; indices >> k;) trials.push_back(k);
    if (trials.empty()) continue;
    if (changed) {
      for (size_t k : trials) {
        emit({{"trial", k}, {"status", "input_changed"}, {"error", "the spec or an input file of " + spec.file.string() + " changed"}});
      }
    } else if (trials.size() == 1) {
      emit(run_trial(spec, trials.front(), campaign_dir, twins, exec_nodes ? nullptr : &node_starter));
    } else {
      run_trial_group(spec, trials, campaign_dir, exec_nodes ? nullptr : &node_starter, emit);
    }
  }
  return 0;
}

namespace {

// Every shard folder's results, one per trial: identical duplicates dropped (and counted), two different
// results for a trial refused, naming the trial and the folders.
std::map<size_t, nlohmann::json> union_of_shards(const CampaignSpec& spec, const std::vector<std::filesystem::path>& shard_dirs,
                                                 size_t& duplicates) {
  const nlohmann::json identity = campaign_identity(spec, Shard{});
  std::map<size_t, std::pair<nlohmann::json, std::filesystem::path>> by_trial;
  for (const auto& d : shard_dirs) {
    if (const auto pid = FolderLock::holder(d)) throw UsageError(FolderLock::in_use(d, *pid));
    check_same_campaign(d, identity, false);
    auto results = read_results(d / "results.jsonl", false);
    duplicates += keep_first_of_each_trial(results);
    for (auto& r : results) {
      const size_t k = r.at("trial").get<size_t>();
      auto [it, inserted] = by_trial.emplace(k, std::make_pair(r, d));
      if (inserted) continue;
      if (it->second.first != r) {
        throw UsageError("trial " + std::to_string(k) + " has two different results, in " + it->second.second.string() +
                         " and " + d.string());
      }
      ++duplicates;
    }
  }
  std::map<size_t, nlohmann::json> results;
  for (auto& [k, entry] : by_trial) results.emplace(k, std::move(entry.first));
  return results;
}

}  // namespace

CampaignOutcome merge_campaigns(const CampaignSpec& spec, const std::vector<std::filesystem::path>& shard_dirs,
                                const std::filesystem::path& out_dir, bool force) {
  namespace fs = std::filesystem;
  if (fs::exists(out_dir) && !force) {
    throw UsageError("output folder " + out_dir.string() + " exists: choose another --out or pass --force");
  }
  ReportTiming timing;
  const auto by_trial = union_of_shards(spec, shard_dirs, timing.duplicates_dropped);
  report_duplicates(timing.duplicates_dropped);
  fs::create_directories(out_dir);
  const FolderLock lock(out_dir);
  clear_folder(out_dir);
  write_file_atomically(out_dir / "campaign.json", campaign_identity(spec, Shard{}).dump(2) + "\n");
  std::vector<nlohmann::json> results;
  for (const auto& [k, r] : by_trial) results.push_back(r);
  write_file_atomically(out_dir / "results.jsonl", result_lines(results));
  std::vector<size_t> all(spec.total_trials());
  for (size_t k = 0; k < all.size(); ++k) all[k] = k;
  CampaignOutcome outcome;
  outcome.trials_skipped = timing.duplicates_dropped;
  outcome.passed = write_campaign_report(spec, results, all, out_dir, timing, false);
  return outcome;
}

}  // namespace hil::harness
