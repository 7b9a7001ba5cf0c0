#include "hil/regression/suite.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <iomanip>
#include <list>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include <sys/wait.h>

#include "hil/regression/streams.hpp"
#include "hil/report/child_process.hpp"
#include "hil/report/file_io.hpp"
#include "hil/report/output_folder.hpp"
#include "hil/run/scenario.hpp"
#include "hil/run/yaml_fields.hpp"

namespace hil::harness {
namespace {

volatile std::sig_atomic_t suite_stop = 0;
using Clock = std::chrono::steady_clock;

std::vector<std::filesystem::path> yaml_files_in(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A suite file's scenario paths, relative to it; empty when `file` is not a suite file.
std::optional<std::vector<std::filesystem::path>> suite_file(const std::filesystem::path& file, std::string& name) {
  const YAML::Node root = parse_file(file);
  if (!root.IsMap() || !root["suite"]) return std::nullopt;
  Fields f(root, "", file);
  name = f.required<std::string>("suite");
  const YAML::Node list = f.raw("scenarios");
  if (!list || !list.IsSequence() || list.size() == 0) f.fail(list ? list : root, "scenarios", "must be a list of scenario files");
  std::vector<std::filesystem::path> files;
  for (const auto& item : list) {
    if (!item.IsScalar()) f.fail(item, "scenarios", "must be a list of scenario files");
    files.push_back(file.parent_path() / item.Scalar());
  }
  f.finish();
  return files;
}

std::string seconds(double s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << s << " s";
  return out.str();
}

// What one finished `hil run` left: its verdicts from summary.json, its result from its exit code.
ScenarioOutcome outcome_of(const SuiteScenario& s, int status, bool timed_out, double wall_s,
                           const std::filesystem::path& run_dir, const std::filesystem::path& log) {
  ScenarioOutcome o;
  o.name = s.name;
  o.file = s.file;
  o.wall_s = wall_s;
  o.exit_code = timed_out ? 4 : WIFEXITED(status) ? WEXITSTATUS(status) : 4;
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(read_file(run_dir / "summary.json"));
    o.expectations = expectations_from_summary(summary);
  } catch (const std::exception&) {
    // No summary: the run never got going; its log says why.
  }
  switch (o.exit_code) {
    case 0: o.result = "passed"; break;
    case 1: o.result = "failed"; break;
    case 3: o.result = "node_failed"; break;
    case 130: o.result = "interrupted"; break;
    default: o.result = timed_out ? "timeout" : "error";
  }
  for (const auto& e : o.expectations) {
    if (!e.passed) {
      o.message = e.name + ": expected " + e.expected + ", got " + e.actual;
      break;
    }
  }
  if (o.exit_code != 0 && o.exit_code != 1) {
    if (summary.contains("error")) {
      o.message = summary["error"].value("what", "");
    } else {
      std::string text;
      try {
        text = read_file(log);
      } catch (const std::exception&) {
      }
      const auto at = text.find("error: ");
      o.message = at != std::string::npos ? text.substr(at, text.find('\n', at) - at)
                  : timed_out         ? "killed after the suite's timeout"
                                      : "hil run " + describe_exit(status);
    }
  }
  return o;
}

struct Running {
  Running(size_t i, ChildProcess p, Clock::time_point t) : index(i), process(std::move(p)), start(t) {}
  size_t index;
  ChildProcess process;
  Clock::time_point start;
};

// Firmware A/B: the suite again with the baseline's arguments into OUT/baseline/, then each scenario's
// two runs diffed stream by stream.
void compare_with_baseline(const Suite& suite, const SuiteOptions& options, const OutputFolder& folder, SuiteResult& result) {
  SuiteOptions baseline = options;
  baseline.out_dir = folder.file("baseline");
  baseline.run_arguments = options.baseline_run_arguments;
  baseline.baseline_run_arguments.clear();
  if (options.progress) {
    baseline.progress = [&options](const std::string& line) { options.progress("baseline " + line); };
  }
  const SuiteResult base = run_suite(suite, baseline);
  for (size_t i = 0; i < result.outcomes.size(); ++i) {
    auto& o = result.outcomes[i];
    o.baseline_result = base.outcomes[i].result;
    try {
      const auto diffs = diff_streams(read_run_streams(folder.file(o.name)), read_run_streams(baseline.out_dir / o.name), {});
      for (const auto& d : diffs) {
        if (d.differs()) o.streams_differing.push_back(d.stream);
      }
      if (!o.streams_differing.empty()) o.baseline_divergence = first_divergence_text(diffs);
    } catch (const std::exception& e) {
      o.baseline_divergence = std::string("not compared: ") + e.what();
    }
    if (options.progress) {
      options.progress("A/B " + o.name + ": " + (o.streams_differing.empty() ? "same as the baseline" : o.baseline_divergence));
    }
  }
}

}  // namespace

void request_suite_stop() { suite_stop = 1; }

Suite load_suite(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& profiles_dir) {
  Suite suite;
  std::vector<std::filesystem::path> files;
  for (const auto& input : inputs) {
    if (std::filesystem::is_directory(input)) {
      const auto found = yaml_files_in(input);
      if (found.empty()) throw ConfigError(input, 0, "(folder)", "holds no *.yaml scenario");
      files.insert(files.end(), found.begin(), found.end());
      if (suite.name.empty()) suite.name = std::filesystem::absolute(input).lexically_normal().filename().string();
      continue;
    }
    std::string name;
    if (auto listed = suite_file(input, name)) {
      files.insert(files.end(), listed->begin(), listed->end());
      if (suite.name.empty()) suite.name = name;
      continue;
    }
    files.push_back(input);
  }
  if (inputs.size() != 1 || suite.name.empty()) suite.name = "suite";
  std::map<std::string, std::filesystem::path> seen;
  for (const auto& file : files) {
    const Scenario scenario = load_scenario(file, profiles_dir);
    const auto expectations = load_expectations(scenario);
    if (const auto [at, fresh] = seen.emplace(scenario.name, file); !fresh) {
      throw ConfigError(file, 1, "name", "'" + scenario.name + "' is also the name of " + at->second.string() +
                                             ": each scenario of a suite needs its own run folder");
    }
    suite.scenarios.push_back({file, scenario.name, expectations.size()});
  }
  return suite;
}

SuiteResult run_suite(const Suite& suite, const SuiteOptions& options) {
  suite_stop = 0;
  OutputFolder folder(options.out_dir, options.force);
  SuiteResult result;
  result.outcomes.resize(suite.scenarios.size());
  std::list<Running> running;
  size_t next = 0, done = 0;
  const size_t total = suite.scenarios.size();
  auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  auto width = std::to_string(total).size();
  auto counter = [&]() {
    std::ostringstream s;
    s << "[" << std::setw(static_cast<int>(width)) << done << "/" << total << "]";
    return s.str();
  };
  while (done < total) {
    while (running.size() < std::max(1u, options.jobs) && next < total && !suite_stop) {
      const auto& s = suite.scenarios[next];
      std::vector<std::string> argv = {options.hil.string(), "run", s.file.string(), "--quiet", "--out",
                                       folder.file(s.name).string()};
      argv.insert(argv.end(), options.run_arguments.begin(), options.run_arguments.end());
      ChildLimits limits;
      limits.output_file = folder.file(s.name + ".log").string();
      running.emplace_back(next, ChildProcess(argv, limits), Clock::now());
      ++next;
    }
    if (running.empty()) break;  // stopped: nothing more will start
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (auto it = running.begin(); it != running.end();) {
      const double wall_s = std::chrono::duration<double>(Clock::now() - it->start).count();
      std::optional<int> status = it->process.poll();
      const bool timed_out = !status && wall_s > options.timeout_s;
      if (timed_out) status = it->process.kill_and_reap();
      if (!status) {
        ++it;
        continue;
      }
      const auto& s = suite.scenarios[it->index];
      auto& o = result.outcomes[it->index];
      o = outcome_of(s, *status, timed_out, wall_s, folder.file(s.name), folder.file(s.name + ".log"));
      ++done;
      size_t passed = 0;
      for (const auto& e : o.expectations) passed += e.passed ? 1 : 0;
      std::ostringstream line;
      line << counter() << " " << std::left << std::setw(11) << o.result << " " << s.name << "  " << seconds(o.wall_s)
           << ", " << passed << "/" << o.expectations.size() << " expectations";
      if (!o.message.empty()) line << "  -- " << o.message;
      say(line.str());
      it = running.erase(it);
    }
  }
  for (size_t i = 0; i < total; ++i) {
    auto& o = result.outcomes[i];
    if (!o.result.empty()) continue;  // ran
    o.name = suite.scenarios[i].name;
    o.file = suite.scenarios[i].file;
    o.result = "interrupted";
    o.exit_code = 130;
    o.message = "not started: the suite was interrupted";
  }
  for (const auto& o : result.outcomes) result.exit_code = std::max(result.exit_code, o.exit_code);
  if (!options.baseline_run_arguments.empty() && !suite_stop) compare_with_baseline(suite, options, folder, result);
  write_junit(folder.file("junit.xml"), suite_junit(suite, result));
  write_file_atomically(folder.file("summary.md"), suite_markdown(suite, result));
  nlohmann::json json = {{"suite", suite.name}, {"exit_code", result.exit_code}, {"scenarios", nlohmann::json::array()}};
  for (const auto& o : result.outcomes) {
    json["scenarios"].push_back({{"name", o.name}, {"file", o.file.string()}, {"result", o.result}, {"exit_code", o.exit_code},
                                 {"wall_s", o.wall_s}, {"message", o.message}, {"expectations", expectations_json(o.expectations)}});
    if (!options.baseline_run_arguments.empty()) {
      json["scenarios"].back()["baseline"] = {{"result", o.baseline_result}, {"first_divergence", o.baseline_divergence},
                                              {"streams_differing", o.streams_differing}};
    }
  }
  write_file_atomically(folder.file("suite.json"), json.dump(2) + "\n");
  folder.commit();
  return result;
}

JunitSuite suite_junit(const Suite& suite, const SuiteResult& result) {
  JunitSuite junit{suite.name, {}};
  for (const auto& o : result.outcomes) {
    JunitCase run{o.name, "run", std::nullopt};
    if (o.result != "passed" && o.result != "failed") run.failure = o.result + ": " + o.message;
    junit.cases.push_back(run);
    const auto cases = expectation_cases(o.name, o.expectations);
    junit.cases.insert(junit.cases.end(), cases.begin(), cases.end());
  }
  return junit;
}

std::string suite_markdown(const Suite& suite, const SuiteResult& result) {
  size_t passed = 0;
  for (const auto& o : result.outcomes) passed += o.result == "passed" ? 1 : 0;
  std::ostringstream md;
  md << "# Regression suite " << suite.name << "\n\n"
     << passed << " of " << result.outcomes.size() << " scenarios passed; exit code " << result.exit_code << ".\n\n"
     << "| scenario | result | expectations passed | wall | first failure |\n|---|---|---|---|---|\n";
  for (const auto& o : result.outcomes) {
    size_t ok = 0;
    for (const auto& e : o.expectations) ok += e.passed ? 1 : 0;
    std::string message = o.message;
    std::replace(message.begin(), message.end(), '|', '/');
    std::replace(message.begin(), message.end(), '\n', ' ');
    md << "| " << o.name << " | " << o.result << " | " << ok << " / " << o.expectations.size() << " | "
       << seconds(o.wall_s) << " | " << message << " |\n";
  }
  const bool ab = std::any_of(result.outcomes.begin(), result.outcomes.end(), [](const auto& o) { return !o.baseline_result.empty(); });
  if (!ab) return md.str();
  md << "\n## Against the baseline firmware\n\n"
     << "| scenario | result | baseline's result | streams differing | first divergence (A: this run, B: the baseline's) |\n"
     << "|---|---|---|---|---|\n";
  for (const auto& o : result.outcomes) {
    std::string streams;
    for (const auto& s : o.streams_differing) streams += (streams.empty() ? "" : ", ") + s;
    std::string first = o.baseline_divergence;
    std::replace(first.begin(), first.end(), '|', '/');
    md << "| " << o.name << " | " << o.result << " | " << o.baseline_result << " | " << (streams.empty() ? "none" : streams)
       << " | " << (first.empty() ? "same" : first) << " |\n";
  }
  return md.str();
}

}  // namespace hil::harness
