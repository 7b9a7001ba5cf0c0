// hil-bench: speed of the closed loop, printed as figures (never a pass/fail test).
//   - sustained real-time factor of the default motion over a long run, for each transport;
//   - the in-process floor: the rig and device models stepped by direct calls, no frames on ZeroMQ;
//   - the end-to-end wall time of the 4-s default scenario, start-up included;
//   - the whole `hil run` process started as a child and timed from outside, beside its loop's figure;
//   - with --long: the whole run's cost per device second and peak RSS at several durations;
//   - with --fault-campaign: a fault campaign with its golden twins shared against one per trial, and
//     with its node processes executed against cloned by fork servers.
// All figures come from one invocation, so they compare as ratios on a shared, noisy machine.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <sys/wait.h>

#include <optional>

#include "bench_fault_campaign.hpp"
#include "hil/run/run_phases.hpp"
#include "hil/device/device_node.hpp"
#include "hil/report/child_process.hpp"
#include "hil/run/scenario.hpp"
#include "hil/report/file_io.hpp"
#include "hil/run/runner.hpp"
#include "hil/rig/rig_node.hpp"
#include "hil/rig/servo_trajectory.hpp"
#include "hil/transport/node.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// CPU seconds (user + system) of this process and of its node processes that have ended.
double cpu_seconds() {
  return hil::harness::process_cpu_s();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The rig's truth of the whole scenario as the device's steps (inputs inline, the firmware's boot
// starting the 200 Hz ADC timer in the first one).
std::vector<hil::v1::Frame> device_steps(const hil::harness::Scenario& scenario) {
  hil::rig::RigNode rig;
  hil::v1::Configure rig_config;
  *rig_config.mutable_rig() = scenario.rig;
  const int64_t end_ns = static_cast<int64_t>(scenario.duration_s * 1e9);
  rig_config.mutable_rig()->set_duration_ns(end_ns);  // a servo scenario computes its trajectory for it
  rig.configure(rig_config);
  std::vector<hil::v1::Frame> steps;
  for (int64_t t = 0; t < end_ns; t += scenario.quantum_ns) {
    hil::v1::Frame step;
    step.mutable_rig_step()->set_t_begin_ns(t);
    step.mutable_rig_step()->set_t_end_ns(t + scenario.quantum_ns);
    hil::v1::Frame truth = rig.step(step);
    hil::v1::Frame device_step;
    auto* d = device_step.mutable_device_step();
    d->set_t_begin_ns(t);
    d->set_t_end_ns(t + scenario.quantum_ns);
    d->mutable_rig()->Swap(truth.mutable_rig_state());
    if (t == 0) {
      auto* adc = d->mutable_firmware()->add_adc_config();
      adc->set_enabled(true);
      adc->set_scan_period_ns(5'000'000);
    }
    steps.push_back(std::move(device_step));
  }
  return steps;
}

// Steps a device through `steps`; throws if it produced no scans (a broken benchmark, not a slow one).
void run_device(const std::vector<hil::v1::Frame>& steps, const hil::v1::DeviceProfile& profile, uint64_t seed) {
  hil::device::DeviceNode device;
  hil::v1::Configure device_config;
  *device_config.mutable_device()->mutable_profile() = profile;
  device_config.mutable_device()->set_seed(seed);
  device.configure(device_config);
  uint64_t scans = 0;
  for (const auto& step : steps) scans += static_cast<uint64_t>(device.step(step).device_output().scans_size());
  if (scans == 0) throw std::runtime_error("benchmark: the device produced no scans");
}

// The models alone (rig, then device): what the loop would cost if frames were free.
double floor_seconds(const hil::harness::Scenario& scenario) {
  const auto start = Clock::now();
  run_device(device_steps(scenario), scenario.profile, scenario.seed);
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The device alone: its inputs computed beforehand, then only the device's steps timed. Returns CPU
// seconds per device second.
double device_cpu_per_second(const hil::harness::Scenario& scenario, const hil::v1::DeviceProfile& profile) {
  const auto steps = device_steps(scenario);
  const double cpu0 = cpu_seconds();
  run_device(steps, profile, scenario.seed);
  return (cpu_seconds() - cpu0) / scenario.duration_s;
}

// The rig node alone over `duration_s` (inputs inline, no device link): CPU seconds per device second.
double rig_cpu_per_second(const hil::harness::Scenario& scenario, double duration_s, bool servo,
                          const std::filesystem::path& cache_dir) {
  hil::rig::RigNode rig;
  hil::v1::Configure configure;
  *configure.mutable_rig() = scenario.rig;
  const auto end_ns = static_cast<int64_t>(std::llround(duration_s * 1e9));
  configure.mutable_rig()->mutable_servo()->set_enabled(servo);
  configure.mutable_rig()->set_duration_ns(end_ns);
  configure.mutable_rig()->set_trajectory_cache_dir(cache_dir.string());
  const double cpu0 = cpu_seconds();
  rig.configure(configure);
  uint64_t samples = 0;
  for (int64_t t = 0; t < end_ns; t += scenario.quantum_ns) {
    hil::v1::Frame step;
    step.mutable_rig_step()->set_t_end_ns(std::min(t + scenario.quantum_ns, end_ns));
    samples += rig.step(step).rig_state().sample_count();
  }
  if (samples == 0) throw std::runtime_error("benchmark: the rig produced no samples");
  return (cpu_seconds() - cpu0) / duration_s;
}

// The servo axis alone with one integration method: CPU seconds per device second and its steps (CVODE
// steps, or the exact method's pieces).
std::pair<double, long> servo_axis_cost(const hil::harness::Scenario& scenario, double duration_s,
                                        hil::rig::SolverMethod method) {
  hil::rig::ServoOptions options = hil::rig::servo_options_for(scenario.rig);
  options.solver.method = method;
  hil::rig::ServoAxis axis(options, hil::rig::axis_law_for(scenario.rig.law()).commanded());
  const auto end_ns = static_cast<int64_t>(std::llround(duration_s * 1e9));
  const double cpu0 = cpu_seconds();
  double sum = 0;
  for (int64_t t = 0; t <= end_ns; t += scenario.rig.sample_period_ns()) {
    axis.advance_to(t);
    sum += axis.sample().position;
  }
  if (!std::isfinite(sum)) throw std::runtime_error("benchmark: the servo diverged");
  return {(cpu_seconds() - cpu0) / duration_s, axis.solver_steps()};
}

// Rig cost per device second with the servo off and on (computed, reused from the cache file, reused
// in memory), and the servo axis alone with each integration method.
nlohmann::json rig_figures(const std::string& scenario_file, double duration_s, int repeats,
                           const std::filesystem::path& scratch) {
  const auto scenario = hil::harness::load_scenario(scenario_file, hil::harness::default_profiles_dir());
  if (!scenario.rig.servo().enabled()) throw std::runtime_error("--rig-scenario: needs a scenario with rig.servo on");
  nlohmann::json f;
  f["scenario"] = scenario.name;
  f["duration_s"] = duration_s;
  auto measure = [&](auto&& once) {
    std::vector<double> v;
    for (int i = 0; i < repeats; ++i) v.push_back(once(i));
    return median(v);
  };
  const double off = measure([&](int) { return rig_cpu_per_second(scenario, duration_s, false, {}); });
  const double computed = measure([&](int i) {
    hil::rig::clear_servo_trajectory_memory();
    return rig_cpu_per_second(scenario, duration_s, true, scratch / ("rig-cache-" + std::to_string(i)));
  });
  const double from_file = measure([&](int i) {
    hil::rig::clear_servo_trajectory_memory();
    return rig_cpu_per_second(scenario, duration_s, true, scratch / ("rig-cache-" + std::to_string(i)));
  });
  const double from_memory = measure([&](int) { return rig_cpu_per_second(scenario, duration_s, true, {}); });
  hil::rig::clear_servo_trajectory_memory();
  std::cout << "\nrig node alone, " << scenario.name << ", " << duration_s << " device s: CPU s per device s\n";
  auto line = [](const std::string& name, double cost, double off_cost) {
    std::cout << std::left << std::setw(46) << name << std::right << std::scientific << std::setprecision(3)
              << std::setw(12) << cost << std::fixed << std::setprecision(1) << std::setw(10) << cost / off_cost
              << " x off\n";
  };
  line("servo off (commanded law)", off, off);
  line("servo on, trajectory computed", computed, off);
  line("servo on, trajectory from the cache file", from_file, off);
  line("servo on, trajectory reused in memory", from_memory, off);
  f["rig_cpu_s_per_device_s"] = {{"servo_off", off},
                                 {"servo_on_computed", computed},
                                 {"servo_on_cache_file", from_file},
                                 {"servo_on_memory", from_memory},
                                 {"ratio_on_computed_to_off", computed / off}};
  for (const auto method :
       {hil::rig::SolverMethod::exact, hil::rig::SolverMethod::adams, hil::rig::SolverMethod::bdf}) {
    const char* name = hil::rig::solver_method_name(method);
    long steps = 0;
    const double cost = measure([&](int) {
      const auto [c, n] = servo_axis_cost(scenario, duration_s, method);
      steps = n;
      return c;
    });
    const bool exact = method == hil::rig::SolverMethod::exact;
    const std::string label = exact ? std::string("servo axis alone, exact") : std::string("servo axis alone, CVODE ") + name;
    std::cout << std::left << std::setw(46) << label << std::right
              << std::scientific << std::setprecision(3) << std::setw(12) << cost << std::fixed
              << std::setprecision(2) << std::setw(10) << static_cast<double>(steps) / (duration_s * 1e4)
              << (exact ? " pieces per servo sample\n" : " steps per servo sample\n");
    f["servo_axis_alone"][name] = {{"cpu_s_per_device_s", cost}, {"solver_steps", steps}};
  }
  return f;
}

// One row of the printed table: wall and CPU seconds for `device_s` of device time.
void print_row(const std::string& name, double wall_s, double device_s, double cpu_s) {
  std::cout << std::left << std::setw(38) << name << std::right << std::fixed << std::setprecision(3)
            << std::setw(10) << wall_s << std::setprecision(0) << std::setw(14) << device_s / wall_s
            << std::setprecision(3) << std::setw(10) << cpu_s << std::setprecision(0) << std::setw(16)
            << device_s / cpu_s << "\n";
}

// ---- The whole `hil run` process, as a user starts it: timed from outside, peak RSS sampled. ----

struct ProcessFigures {
  double wall_s = 0, cpu_s = 0;
  double peak_rss_mb = 0;  // VmHWM of the hil process, sampled every 10 ms while it runs
  nlohmann::json summary;  // the run's summary.json
};

// The high-water mark of a running process's resident set, in MB (0 once it has ended).
double peak_rss_mb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0;
}

// Starts `hil run FILE --duration D --transport T --out DIR --quiet` beside this executable and waits
// for it (bounded: an hour of wall per device hour and a minute); throws if it fails.
ProcessFigures whole_run(const std::string& scenario_file, double duration_s, const std::string& transport,
                         const std::filesystem::path& out_dir) {
  std::error_code ec;
  const auto bin = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
  const std::vector<std::string> argv{(bin / "hil").string(), "run", scenario_file, "--duration",
                                      std::to_string(duration_s), "--transport", transport, "--out",
                                      out_dir.string(), "--force", "--quiet"};
  ProcessFigures f;
  const double cpu0 = cpu_seconds();
  const auto start = Clock::now();
  hil::harness::ChildProcess child(argv, hil::harness::ChildLimits{});
  const auto deadline = start + std::chrono::seconds(60 + static_cast<int64_t>(duration_s));
  std::optional<int> status;
  while (!(status = child.wait_for(std::chrono::milliseconds(10)))) {
    f.peak_rss_mb = std::max(f.peak_rss_mb, peak_rss_mb(child.pid()));
    if (Clock::now() > deadline) {
      child.kill_and_reap();
      throw std::runtime_error("benchmark: hil run " + scenario_file + " did not end in time");
    }
  }
  f.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  f.cpu_s = cpu_seconds() - cpu0;
  if (!WIFEXITED(*status) || WEXITSTATUS(*status) != 0) {
    throw std::runtime_error("benchmark: hil run " + scenario_file + " " + hil::harness::describe_exit(*status));
  }
  f.summary = nlohmann::json::parse(std::ifstream(out_dir / "summary.json"));
  return f;
}

// Whole-process rows: the run timed from outside against the loop's own figure (summary.json).
nlohmann::json whole_process_figures(const std::string& scenario_file, double duration_s, int repeats,
                                     const std::filesystem::path& scratch) {
  nlohmann::json figures;
  for (const std::string transport : {"ipc", "inproc"}) {
    std::vector<double> walls, cpus, loops;
    for (int i = 0; i < repeats; ++i) {
      const auto f = whole_run(scenario_file, duration_s, transport, scratch / ("whole-" + transport));
      walls.push_back(f.wall_s);
      cpus.push_back(f.cpu_s);
      loops.push_back(f.summary["wall_time_s"].get<double>());
    }
    const double wall = median(walls), cpu = median(cpus), loop = median(loops);
    print_row("whole hil run, " + transport, wall, duration_s, cpu);
    figures[transport] = {{"wall_s", wall},
                          {"cpu_s", cpu},
                          {"realtime_factor", duration_s / wall},
                          {"loop_wall_s", loop},
                          {"loop_realtime_factor", duration_s / loop}};
  }
  return figures;
}

// --long: the whole run's cost per device second and its peak RSS, against the shortest duration's.
nlohmann::json long_figures(const std::string& scenario_file, const std::vector<double>& durations_s,
                            const std::filesystem::path& scratch) {
  std::cout << "\nwhole hil run, inproc, " << scenario_file << " (one run each)\n"
            << std::left << std::setw(14) << "device s" << std::right << std::setw(10) << "wall s" << std::setw(16)
            << "wall s / dev s" << std::setw(12) << "vs first" << std::setw(14) << "peak RSS MB" << std::setw(10)
            << "loop s" << "\n";
  nlohmann::json rows = nlohmann::json::array();
  double first_cost = 0;
  for (const double d : durations_s) {
    const auto f = whole_run(scenario_file, d, "inproc", scratch / "long");
    const double cost = f.wall_s / d;
    if (first_cost == 0) first_cost = cost;
    std::cout << std::left << std::setw(14) << std::fixed << std::setprecision(0) << d << std::right
              << std::setprecision(2) << std::setw(10) << f.wall_s << std::scientific << std::setprecision(3)
              << std::setw(16) << cost << std::fixed << std::setprecision(2) << std::setw(12) << cost / first_cost
              << std::setprecision(0) << std::setw(14) << f.peak_rss_mb << std::setprecision(2) << std::setw(10)
              << f.summary["wall_time_s"].get<double>() << "\n";
    rows.push_back({{"device_s", d},
                    {"wall_s", f.wall_s},
                    {"wall_s_per_device_s", cost},
                    {"cost_against_first", cost / first_cost},
                    {"peak_rss_mb", f.peak_rss_mb},
                    {"phases", f.summary.value("phases", nlohmann::json::object())}});
  }
  return rows;
}

struct BenchArgs {
  std::string scenario_file = "scenarios/rotation_60deg_1hz.yaml", json_out;
  double duration_s = 60.0, quantum_ms = 0;
  int repeats = 3;
  std::vector<std::string> transports = {"inproc", "ipc", "tcp"};
  std::string rig_scenario = "scenarios/bench_rotation_60deg_1hz.yaml";
  bool rig_only = false;
  bool long_runs = false;
  std::vector<double> long_durations_s = {60, 3600, 10000};
  std::string fault_campaign, fault_shard;
  int jobs = 2;
  // Table II (6 rows of 1000 trials): one trial in six, its 1000 trials of 4 s.
  std::string campaign = "scenarios/campaigns/table2_simulation_4s.yaml", campaign_shard = "0/6";
};

// The models alone in one thread, no frames: the floor of the closed loop.
nlohmann::json floor_figures(const hil::harness::Scenario& scenario, int repeats) {
  std::vector<double> walls, cpus;
  for (int i = 0; i < repeats; ++i) {
    const double cpu0 = cpu_seconds();
    walls.push_back(floor_seconds(scenario));
    cpus.push_back(cpu_seconds() - cpu0);
  }
  const double wall = median(walls), cpu = median(cpus);
  print_row("floor (models, no frames)", wall, scenario.duration_s, cpu);
  return {{"wall_s", wall}, {"cpu_s", cpu}, {"realtime_factor", scenario.duration_s / wall}};
}

// The device node's CPU cost per device second with each of two profiles.
nlohmann::json device_figures(const hil::harness::Scenario& scenario, int repeats) {
  nlohmann::json figures;
  for (const char* name : {"ideal", "paper"}) {
    std::vector<double> costs;
    const auto profile = hil::harness::load_profile(hil::harness::default_profiles_dir() / (std::string(name) + ".yaml"));
    for (int i = 0; i < repeats; ++i) costs.push_back(device_cpu_per_second(scenario, profile));
    const double cost = median(costs);
    print_row("device alone, " + std::string(name) + " profile", cost * scenario.duration_s, scenario.duration_s,
              cost * scenario.duration_s);
    figures[name] = {{"cpu_s_per_device_s", cost}, {"realtime_factor", 1.0 / cost}};
  }
  return figures;
}

// The whole loop sustained, on each transport.
nlohmann::json sustained_figures(const hil::harness::Scenario& scenario, const std::vector<std::string>& transports,
                                 int repeats, const std::filesystem::path& scratch) {
  nlohmann::json figures;
  for (const auto& name : transports) {
    std::vector<double> walls, cpus;
    for (int i = 0; i < repeats; ++i) {
      hil::harness::RunOptions options;
      options.transport = hil::transport::parse_kind(name);
      options.out_dir = scratch / (name + std::to_string(i));
      // The loop's own wall and processor time (node start-up and stepping), not the analysis after it.
      const auto result = hil::harness::run_scenario(scenario, options);
      cpus.push_back(result.summary["phases"]["loop_cpu_s"].get<double>());
      walls.push_back(result.summary["wall_time_s"].get<double>());
    }
    const double wall = median(walls), cpu = median(cpus);
    print_row(name + (name == "inproc" ? " (one process)" : " (each node a process)"), wall, scenario.duration_s, cpu);
    figures[name] = {{"wall_s", wall}, {"cpu_s", cpu}, {"realtime_factor", scenario.duration_s / wall}};
  }
  return figures;
}

// What a user waits for: the scenario as it is, node start-up and outputs included.
nlohmann::json end_to_end_figures(const hil::harness::Scenario& scenario, int repeats, const std::filesystem::path& scratch) {
  std::vector<double> walls, cpus;
  for (int i = 0; i < repeats; ++i) {
    const auto start = Clock::now();
    const double cpu0 = cpu_seconds();
    hil::harness::RunOptions options;
    options.transport = hil::transport::Kind::ipc;
    options.out_dir = scratch / ("e2e" + std::to_string(i));
    hil::harness::run_scenario(scenario, options);
    cpus.push_back(cpu_seconds() - cpu0);
    walls.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  }
  const double wall = median(walls), cpu = median(cpus);
  print_row("end to end, " + std::to_string(static_cast<int>(scenario.duration_s)) + "-s scenario, ipc", wall,
            scenario.duration_s, cpu);
  return {{"device_s", scenario.duration_s}, {"wall_s", wall}, {"cpu_s", cpu}};
}

nlohmann::json all_figures(const BenchArgs& args, const std::filesystem::path& scratch) {
  auto scenario = hil::harness::load_scenario(args.scenario_file, hil::harness::default_profiles_dir());
  if (args.quantum_ms > 0) scenario.quantum_ns = static_cast<int64_t>(std::llround(args.quantum_ms * 1e6));
  nlohmann::json figures;
  figures["scenario"] = scenario.name;
  figures["quantum_ns"] = scenario.quantum_ns;
  figures["duration_s"] = args.duration_s;
  figures["repeats"] = args.repeats;
  if (args.long_runs) {
    figures["long"] = long_figures(args.scenario_file, args.long_durations_s, scratch);
    return figures;
  }
  if (!args.fault_campaign.empty()) {
    figures["fault_campaign"] = hil::bench::fault_campaign_figures(args.fault_campaign, args.fault_shard, args.jobs, scratch);
    return figures;
  }
  if (!args.rig_only) {
    std::cout << "scenario " << scenario.name << ", quantum " << scenario.quantum_ns / 1e6 << " ms, " << args.duration_s
              << " s sustained runs, median of " << args.repeats << "\n\n";
    std::cout << std::left << std::setw(38) << "configuration" << std::right << std::setw(10) << "wall s"
              << std::setw(14) << "real-time x" << std::setw(10) << "cpu s" << std::setw(16) << "per cpu-s x" << "\n";
    auto long_scenario = scenario;
    long_scenario.duration_s = args.duration_s;
    figures["floor"] = floor_figures(long_scenario, args.repeats);
    figures["device_alone"] = device_figures(long_scenario, args.repeats);
    figures["sustained"] = sustained_figures(long_scenario, args.transports, args.repeats, scratch);
    figures["end_to_end_ipc"] = end_to_end_figures(scenario, args.repeats, scratch);
    figures["whole_process"] = whole_process_figures(args.scenario_file, args.duration_s, args.repeats, scratch);
    // The rig scenario as a user starts it: the servo's trajectory computed (no --rig-cache), over ipc.
    const auto servo = whole_run(args.rig_scenario, args.duration_s, "ipc", scratch / "whole-servo");
    print_row("whole hil run, ipc, servo computed", servo.wall_s, args.duration_s, servo.cpu_s);
    figures["whole_process_rig_scenario_ipc"] = {{"scenario", args.rig_scenario}, {"wall_s", servo.wall_s},
                                                 {"cpu_s", servo.cpu_s}, {"realtime_factor", args.duration_s / servo.wall_s}};
    if (!args.campaign.empty()) {
      figures["campaign"] = hil::bench::campaign_rate_figures(args.campaign, args.campaign_shard, args.jobs, scratch);
    }
  }

  figures["rig"] = rig_figures(args.rig_scenario, args.duration_s, args.repeats, scratch);
  return figures;
}

}  // namespace

int main(int argc, char** argv) {
  hil::transport::keep_large_buffers_on_heap();
  CLI::App app{"hil-bench: real-time factor of the closed loop"};
  BenchArgs args;
  app.add_option("--scenario", args.scenario_file, "scenario whose motion is run");
  app.add_option("--duration", args.duration_s, "virtual seconds of the sustained runs")->check(CLI::PositiveNumber);
  app.add_option("--quantum-ms", args.quantum_ms, "lockstep quantum (default: the scenario's)");
  app.add_option("--repeats", args.repeats, "runs per figure (the median is reported)")->check(CLI::Range(1, 50));
  app.add_option("--transports", args.transports, "transports to measure");
  app.add_option("--json", args.json_out, "also write the figures to this JSON file");
  app.add_option("--rig-scenario", args.rig_scenario, "scenario with rig.servo on for the rig's cost (servo on vs off)");
  app.add_flag("--rig-only", args.rig_only, "measure only the rig's cost");
  app.add_flag("--long", args.long_runs,
               "only the whole run's cost per device second and peak RSS at --long-durations");
  app.add_option("--long-durations", args.long_durations_s, "device seconds of the --long runs (default 60 3600 10000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--fault-campaign", args.fault_campaign,
                 "only this fault campaign spec: its golden twins shared against one per trial, its nodes from fork "
                 "servers against executed (CPU seconds, outcomes)");
  app.add_option("--fault-shard", args.fault_shard, "I/N: only that shard of the --fault-campaign's trials");
  app.add_option("-j,--jobs", args.jobs, "workers of the campaign runs (default 2)")->check(CLI::Range(1, 256));
  app.add_option("--campaign", args.campaign,
                 "campaign whose trials per second are measured (default Table II's spec; empty: none)");
  app.add_option("--campaign-shard", args.campaign_shard, "I/N: the --campaign's trials run (default 0/6: 1000 of Table II's 6000)");
  CLI11_PARSE(app, argc, argv);

  const auto scratch = std::filesystem::temp_directory_path() / ("hil-bench-" + std::to_string(::getpid()));
  try {
    const nlohmann::json figures = all_figures(args, scratch);
    std::filesystem::remove_all(scratch);
    if (!args.json_out.empty()) hil::harness::write_file(args.json_out, figures.dump(2) + "\n");
    return 0;
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove_all(scratch, ignored);
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
