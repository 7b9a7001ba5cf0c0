// Runs a scenario: starts the three nodes (rig, device, firmware) as processes or in-process threads,
// steps them in lockstep virtual time, decodes the radio stream and writes the run's folder.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "hil/run/scenario.hpp"
#include "hil/run/waveform_trace.hpp"
#include "hil/analysis/pose_comparison.hpp"
#include "hil/transport/link.hpp"

namespace hil::harness {

class Receiver;
class NodeStarter;  // hil/report/child_process.hpp

// A node died, stopped answering or reported an error. Names the node and the virtual time it reached.
class NodeFailure : public std::runtime_error {
 public:
  NodeFailure(const std::string& node, int64_t t_ns, const std::string& what);
  const std::string& node() const { return node_; }
  int64_t t_ns() const { return t_ns_; }

 private:
  std::string node_;
  int64_t t_ns_;
};

// A node failure's text without the process id it names ("node 'rig' (pid 4242) was killed by ..."):
// the pid differs on every run, and what a campaign records of a trial must come out the same on a rerun.
std::string without_node_pid(std::string what);

// Bad command-line input discovered by the runner (exit code 2, nothing written).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NodeFaultRequest {
  std::string node;  // "rig" | "device" | "firmware"
  hil::v1::NodeFault fault;
};
// "firmware:crash@1.5" / "device:hang@0.2" (time in virtual seconds); throws UsageError.
NodeFaultRequest parse_node_fault(const std::string& text);

struct RunOptions {
  hil::transport::Kind transport = hil::transport::Kind::ipc;
  std::filesystem::path out_dir;          // empty: write nothing (benchmarks)
  bool force = false;                     // replace an existing out_dir
  std::filesystem::path node_bin_dir;     // where hil-rig, hil-device, hil-firmware are; empty: beside this executable
  double node_timeout_s = 10.0;           // wall time a node may take to answer one frame
  std::vector<NodeFaultRequest> faults;
  std::string scenario_file_label;        // how the scenario file is named in summary.json
  std::filesystem::path rig_cache_dir;    // servo trajectories reused across runs; empty: computed each run
  // A node's own command line instead of build/bin/hil-NAME (process transports): argv[0] and its
  // arguments, to which the node arguments (--connect ENDPOINT --name NAME --parent-pid PID) are appended.
  std::map<std::string, std::vector<std::string>> node_commands;
  // Called with the finished summary before summary.json is written, also for a failed run: the
  // regression layer adds its expectations' verdicts and writes junit.xml into `folder` (the run's
  // staged folder; empty when the run writes none).
  std::function<void(nlohmann::json& summary, const Receiver& receiver, const std::filesystem::path& folder)> on_summary;
  std::ostream* progress = nullptr;       // one line as each long phase starts (`hil run` without --quiet: stderr)
  bool keep_decoded = false;              // fill RunResult::decoded (a long run's scans are tens of MB)
  std::optional<WaveformTraceRequest> trace;  // --trace: the device's waveforms into an FST file
  bool plots = true;                      // false: the folder's data files without pose.svg/png, channels.svg
                                          // (campaign trials that are read, not looked at)
  // A fault trial's golden twin (a folder of this scenario without its faults, same seed and options):
  // when this run's samples.csv and truth.csv are the twin's byte for byte, its pose.csv and summary
  // "pose" (with "from_twin") are copied instead of reconstructed again. Only with plots off.
  std::filesystem::path pose_twin_dir;
  // Process nodes started through this (a campaign worker's fork servers); null: each executed. Either
  // way the same programs from their first line: the same bits.
  NodeStarter* node_starter = nullptr;
  // Forks every node at this virtual time, a quantum boundary (docs/protocol.md, "Forking a run"), and
  // runs the rest on the clones, the nodes' faults given with the Fork instead of Configure (none may
  // start before it). Process transports only. The run's outputs are the same bits as without: what a
  // campaign reuses a golden twin's prefix by.
  std::optional<int64_t> fork_nodes_at_ns;
};

// Asks a running run_scenario to stop at the end of its current quantum, keep everything written so far
// and mark the run "interrupted" (safe to call from a signal handler).
void request_stop();

struct RunResult {
  bool interrupted = false;  // request_stop() ended the run early
  nlohmann::json summary;   // also written as DIR/summary.json
  std::string table;        // the result table, also written as DIR/summary.txt
  DecodedImu decoded;       // with RunOptions::keep_decoded: the decoded scans in nominal SI units (what `hil calibrate` averages)
  // The receiver accepted other packets than the channel delivered intact (status radio_accounting_failed).
  bool radio_accounting_failed = false;
  // Faults that should have been confirmed and were not (status fault_not_confirmed), one line each.
  std::vector<std::string> unconfirmed_faults;
};

RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

// A branch of a faultless run (docs/fault-injection.md, "Prefix reuse"): at the quantum boundary t_ns the
// harness forks itself and every node, and the copies go on as run_scenario(scenario, options) would have
// gone on from t = 0, to the same bits. `scenario` is the run's with faults added, all of which start
// after t_ns (branch_point_ns gives the latest t_ns); `options` may differ from the run's in out_dir,
// force, faults (node faults, also after t_ns), pose_twin_dir, scenario_file_label and on_summary.
struct RunBranch {
  int64_t t_ns = 0;
  Scenario scenario;
  RunOptions options;
  // Called in the branch's own process once its run has ended and its folder is written (a run that
  // failed too): what the branch reports to the run that forked it.
  std::function<std::string()> report;
};

// How a branch ended: its report, or why there is none (it crashed, took too long, could not start).
struct BranchEnd {
  std::optional<std::string> report;
  std::string failure;
};

struct BranchPlan {
  std::vector<RunBranch> branches;  // in the order of their t_ns
  // Called in the forking run as each branch ends, before the next one starts.
  std::function<void(size_t index, const BranchEnd& end)> on_branch_end;
  double branch_wall_limit_s = 600;  // a branch still running after this wall time is killed
};

// The latest quantum boundary at which a faultless run of `scenario` can branch into it with `options`:
// before every fault starts. nullopt when it cannot branch: no fault, one within the first quantum, a
// radio channel fault (the channel takes its faults before its first byte), or a run that cannot fork
// (not ipc, a waveform trace, a node of one's own).
std::optional<int64_t> branch_point_ns(const Scenario& scenario, const RunOptions& options);

// Runs `scenario`, which has no faults, to its last branch's t_ns, branching at each: one branch at a
// time, the run waiting for its end. The run's own folder (`options.out_dir`, required: the branches copy
// their prefix from it) is removed at the end. Throws std::invalid_argument for a plan that breaks
// RunBranch's rules, NodeFailure when the run's own nodes fail; the branches that had not ended by then
// are not reported.
void run_branches(const Scenario& scenario, const RunOptions& options, const BranchPlan& plan);

}  // namespace hil::harness
