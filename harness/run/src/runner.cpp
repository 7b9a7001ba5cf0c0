#include "hil/run/runner.hpp"

#include <openssl/evp.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "hil/device/device_node.hpp"
#include "hil/firmware_host/hal_host.hpp"
#include "hil/analysis/calibration.hpp"
#include "hil/report/child_process.hpp"
#include "hil/report/csv.hpp"
#include "hil/analysis/pose_comparison.hpp"
#include "hil/radio/downlink.hpp"
#include "hil/radio/nvm_image.hpp"
#include "hil/radio/radio_link.hpp"
#include "hil/radio/receiver.hpp"
#include "hil/report/plot.hpp"
#include "hil/report/sha256.hpp"
#include "hil/run/rig_outputs.hpp"
#include "hil/run/run_faults.hpp"
#include "hil/transport/rig_batch.hpp"
#include "hil/run/run_phases.hpp"
#include "hil/rig/rig_node.hpp"
#include "hil/transport/node.hpp"
#include "hil/report/file_io.hpp"
#include "hil/report/output_folder.hpp"
#include "hil/run/yaml_fields.hpp"
#include "branch_pipe.hpp"

namespace hil::harness {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

NodeFailure::NodeFailure(const std::string& node, int64_t t_ns, const std::string& what)
    : std::runtime_error(what), node_(node), t_ns_(t_ns) {}

std::string without_node_pid(std::string what) {
  const size_t at = what.find(" (pid ");
  if (at == std::string::npos) return what;
  const size_t close = what.find(')', at);
  if (close == std::string::npos) return what;
  what.erase(at, close + 1 - at);
  return what;
}

NodeFaultRequest parse_node_fault(const std::string& text) {
  // NODE:KIND@SECONDS
  const auto colon = text.find(':'), at = text.find('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon) {
    throw UsageError("--inject-node-fault: expected NODE:crash@SECONDS or NODE:hang@SECONDS, got '" + text + "'");
  }
  NodeFaultRequest request;
  request.node = text.substr(0, colon);
  if (request.node != "rig" && request.node != "device" && request.node != "firmware") {
    throw UsageError("--inject-node-fault: node must be rig, device or firmware, got '" + request.node + "'");
  }
  const std::string kind = text.substr(colon + 1, at - colon - 1);
  if (kind == "crash") {
    request.fault.set_kind(hil::v1::NodeFault::KIND_CRASH);
  } else if (kind == "hang") {
    request.fault.set_kind(hil::v1::NodeFault::KIND_HANG);
  } else {
    throw UsageError("--inject-node-fault: fault must be crash or hang, got '" + kind + "'");
  }
  try {
    size_t used = 0;
    const double seconds = std::stod(text.substr(at + 1), &used);
    if (used != text.size() - at - 1 || !(seconds >= 0)) throw std::invalid_argument("");
    request.fault.set_at_t_ns(static_cast<int64_t>(std::llround(seconds * 1e9)));
  } catch (const std::exception&) {
    throw UsageError("--inject-node-fault: time must be seconds >= 0, got '" + text.substr(at + 1) + "'");
  }
  return request;
}

namespace {
volatile std::sig_atomic_t stop_requested = 0;
// The analysis after the loop polls the same flag: a stop during it (or before it) ends it at once.
bool analysis_stop_requested() { return stop_requested != 0; }
}

void request_stop() { stop_requested = 1; }

namespace {

std::string seconds_text(int64_t t_ns) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(6) << static_cast<double>(t_ns) * 1e-9 << " s";
  return s.str();
}

std::filesystem::path own_bin_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : exe.parent_path();
}

// How long a node that died a quantum ahead of the others may go unnamed while they still answer.
constexpr auto kAheadNodeGrace = std::chrono::seconds(2);

// One node of the run, as seen by the harness.
struct Node {
  std::string name;
  hil::v1::NodeKind kind;
  std::optional<hil::transport::Link> link;
  std::optional<ChildProcess> process;  // process nodes
  std::thread thread;                   // in-process nodes
  int64_t t_reached_ns = 0;
  bool stopping = false;  // sent Stop: its exit is expected from now on
  std::optional<Clock::time_point> seen_ended;  // when its exit was first seen while it was ahead
};

class Coordinator {
 public:
  Coordinator(const Scenario& scenario, const RunOptions& options)
      : scenario_(scenario), options_(options), timeout_(std::chrono::milliseconds(
                                                     static_cast<int64_t>(options.node_timeout_s * 1000))) {
    if (options_.transport == hil::transport::Kind::ipc) scratch_.emplace();
    nodes_[0].name = "rig";
    nodes_[0].kind = hil::v1::NODE_KIND_RIG;
    nodes_[1].name = "device";
    nodes_[1].kind = hil::v1::NODE_KIND_DEVICE;
    nodes_[2].name = "firmware";
    nodes_[2].kind = hil::v1::NODE_KIND_FIRMWARE;
  }

  ~Coordinator() { tear_down(); }

  Node& rig() { return nodes_[0]; }
  Node& device() { return nodes_[1]; }
  Node& firmware() { return nodes_[2]; }

  void start() {
    for (auto& node : nodes_) {
      node.link.emplace(hil::transport::Link::listen(context_, options_.transport, node.name,
                                                     scratch_ ? &*scratch_ : nullptr));
    }
    for (auto& node : nodes_) launch(node);
    for (auto& node : nodes_) accept(node);
  }

  // Sends `frame` to `node`; a node that dies or takes nothing within the node timeout becomes a
  // NodeFailure. ZeroMQ cannot tell a dead peer from a slow one, so the wait is sliced and the node
  // processes are checked between slices.
  void send(Node& node, const hil::v1::Frame& frame) {
    const auto deadline = Clock::now() + timeout_;
    for (;;) {
      try {
        if (node.link->send(frame, 50ms)) return;
      } catch (const hil::transport::TransportError& e) {
        check_alive(node);  // a dead node is the better report
        throw NodeFailure(node.name, node.t_reached_ns, "link to node '" + node.name + "' broke: " + e.what());
      }
      check_alive(node);
      if (Clock::now() > deadline) {
        std::ostringstream s;
        s << "node '" << node.name << "' took no frame within " << options_.node_timeout_s
          << " s (wall); it had reached virtual time " << seconds_text(node.t_reached_ns);
        throw NodeFailure(node.name, node.t_reached_ns, s.str());
      }
    }
  }

  // The next frame from `node`; a dead, silent or failing node becomes a NodeFailure within bounded time.
  hil::v1::Frame await(Node& node, hil::v1::Frame::BodyCase expected, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      std::optional<hil::v1::Frame> frame;
      try {
        frame = node.link->receive(50ms);
      } catch (const hil::transport::TransportError& e) {
        check_alive(node);
        throw NodeFailure(node.name, node.t_reached_ns, "link to node '" + node.name + "' broke: " + e.what());
      }
      if (frame) {
        if (frame->has_error()) {
          throw NodeFailure(node.name, frame->error().t_ns(),
                            "node '" + node.name + "' reported an error at virtual time " +
                                seconds_text(frame->error().t_ns()) + ": " + frame->error().what());
        }
        if (frame->body_case() != expected) {
          throw NodeFailure(node.name, node.t_reached_ns,
                            "node '" + node.name + "' sent frame " + std::to_string(frame->body_case()) +
                                " where " + std::to_string(expected) + " was expected");
        }
        return std::move(*frame);
      }
      if (expected == hil::v1::Frame::kStopped && stopped_cleanly(node)) {
        // It ended as told; its Stopped frame may still be on the way (the exit can be seen first).
        if (auto last = node.link->receive(1000ms); last && last->body_case() == expected) return std::move(*last);
        hil::v1::Frame stopped;
        stopped.mutable_stopped()->set_t_ns(node.t_reached_ns);
        return stopped;
      }
      check_alive(node);
      if (Clock::now() > deadline) {
        std::ostringstream s;
        s << "node '" << node.name << "' did not answer within " << options_.node_timeout_s
          << " s (wall); it had reached virtual time " << seconds_text(node.t_reached_ns);
        throw NodeFailure(node.name, node.t_reached_ns, s.str());
      }
    }
  }

  hil::v1::Frame await(Node& node, hil::v1::Frame::BodyCase expected) { return await(node, expected, timeout_); }

  void stop_all() {
    hil::v1::Frame stop;
    stop.mutable_stop()->set_reason("end of scenario");
    for (auto& node : nodes_) node.stopping = true;
    for (auto& node : nodes_) send(node, stop);
    for (auto& node : nodes_) await(node, hil::v1::Frame::kStopped);
    for (auto& node : nodes_) reap(node, 5s);
    // The parents of forked nodes last: they reap their clones when this frame comes.
    for (auto& node : parents_) node.stopping = true;
    for (auto& node : parents_) send(node, stop);
    for (auto& node : parents_) await(node, hil::v1::Frame::kStopped);
    for (auto& node : parents_) reap(node, 5s);
  }

  // A fresh endpoint of this run's transport (for the rig -> device input link).
  std::string fresh_endpoint(const std::string& name) const {
    return hil::transport::fresh_endpoint(options_.transport, name, scratch_ ? &*scratch_ : nullptr);
  }

  // Listens for a clone of `node` (the link its Fork names).
  hil::transport::Link listen_for_clone(const Node& node) {
    return hil::transport::Link::listen(context_, options_.transport,
                                        node.name + "-clone-" + std::to_string(::getpid()) + "-" + std::to_string(forks_++),
                                        scratch_ ? &*scratch_ : nullptr);
  }

  // Sends `node` a Fork (docs/protocol.md, "Forking a run") and returns its clone's pid once the node
  // answered Forked; `node` goes on as it was.
  pid_t request_fork(Node& node, hil::v1::Fork fork) {
    hil::v1::Frame frame;
    *frame.mutable_fork() = std::move(fork);
    send(node, frame);
    return static_cast<pid_t>(await(node, hil::v1::Frame::kForked).forked().clone_pid());
  }

  // Goes on with the clone `clone_pid` of `node`, on `clone_link`: its handshake, then its Ready.
  hil::v1::Ready adopt_clone(Node& node, hil::transport::Link clone_link, pid_t clone_pid) {
    node.link.emplace(std::move(clone_link));
    node.process.emplace(ChildProcess::watch_not_a_child(clone_pid));
    accept(node);
    return await(node, hil::v1::Frame::kReady).ready();
  }

  // Forks `node` between two quanta and goes on with its clone; the parent waits, untouched, until the
  // run's end. Returns the clone's Ready.
  hil::v1::Ready fork(Node& node, hil::v1::Fork fork) {
    auto clone_link = listen_for_clone(node);
    fork.set_harness_endpoint(clone_link.endpoint());
    fork.set_harness_pid(static_cast<uint32_t>(::getpid()));
    const pid_t clone = request_fork(node, std::move(fork));
    Node& parent = parents_.emplace_back();
    parent.name = node.name;
    parent.kind = node.kind;
    parent.link = std::move(node.link);
    if (node.process) parent.process.emplace(std::move(*node.process));
    node.process.reset();
    parent.t_reached_ns = node.t_reached_ns;
    return adopt_clone(node, std::move(clone_link), clone);
  }

  // In a branch's process (made by fork()): the nodes, their links and the ipc folder are the parent's,
  // let go without closing or killing anything; their frames so far stay counted in link_report. The
  // context is made anew for the clones' links.
  void let_go_after_fork() {
    links_before_fork_ = link_report();
    for (auto& node : nodes_) let_go(node);
    for (auto& node : parents_) let_go(node);
    parents_.clear();
    context_.renew_after_fork();
    if (scratch_) scratch_->abandon_after_fork();
  }

  // Each node's frames and bytes, its clones' included.
  nlohmann::json link_report() const {
    nlohmann::json report = links_before_fork_;
    auto add = [&](const Node& node) {
      if (!node.link) return;
      auto& r = report[node.name];
      auto count = [&](const char* key, uint64_t n) { r[key] = (r.contains(key) ? r[key].get<uint64_t>() : 0) + n; };
      count("frames_sent", node.link->frames_sent());
      count("frames_received", node.link->frames_received());
      count("bytes_sent", node.link->bytes_sent());
      count("bytes_received", node.link->bytes_received());
      r["endpoint_kind"] = std::string(hil::transport::to_string(options_.transport));
    };
    for (const auto& node : parents_) add(node);
    for (const auto& node : nodes_) add(node);
    return report;
  }

 private:
  static void let_go(Node& node) {
    if (node.link) node.link->abandon_after_fork();
    node.link.reset();
    if (node.process) node.process->abandon_after_fork();
    node.process.reset();
  }

  void launch(Node& node) {
    const std::string endpoint = node.link->endpoint();
    if (options_.transport == hil::transport::Kind::inproc) {
      auto& context = context_;
      if (node.kind == hil::v1::NODE_KIND_RIG) {
        node.thread = std::thread([&context, endpoint, name = node.name] {
          auto link = hil::transport::Link::connect(context, endpoint);
          hil::rig::RigNode rig(&context);
          hil::transport::serve(link, {hil::v1::NODE_KIND_RIG, name}, rig);
        });
      } else if (node.kind == hil::v1::NODE_KIND_DEVICE) {
        node.thread = std::thread([&context, endpoint, name = node.name] {
          auto link = hil::transport::Link::connect(context, endpoint);
          hil::device::DeviceNode device(&context);
          hil::transport::serve(link, {hil::v1::NODE_KIND_DEVICE, name}, device);
        });
      } else {
        node.thread = std::thread([&context, endpoint, name = node.name] {
          hil::firmware_host::attach(hil::transport::Link::connect(context, endpoint), name);
          hil::firmware_host::run_firmware();
        });
      }
      return;
    }
    const std::filesystem::path bin = options_.node_bin_dir.empty() ? own_bin_dir() : options_.node_bin_dir;
    const auto own = options_.node_commands.find(node.name);
    std::vector<std::string> argv = own != options_.node_commands.end()
                                        ? own->second
                                        : std::vector<std::string>{(bin / ("hil-" + node.name)).string()};
    if (::access(argv.front().c_str(), X_OK) != 0) {
      throw NodeFailure(node.name, 0, "cannot start node '" + node.name + "': " + argv.front() + " is not an executable");
    }
    for (const std::string& a : {std::string("--connect"), endpoint, std::string("--name"), node.name,
                                 std::string("--parent-pid"), std::to_string(::getpid())}) {
      argv.push_back(a);
    }
    // No memory or total wall limit: a node lives as long as the run, and its every answer is bounded by
    // the node timeout instead.
    try {
      if (options_.node_starter) {
        node.process.emplace(options_.node_starter->start(argv));
      } else {
        node.process.emplace(argv, ChildLimits{});
      }
    } catch (const ChildError& e) {
      throw NodeFailure(node.name, 0, "cannot start node '" + node.name + "': " + e.what());
    }
  }

  void accept(Node& node) {
    // Start-up takes longer than a step: a process has to load.
    const hil::v1::Frame hello = await(node, hil::v1::Frame::kHello, std::max(timeout_, std::chrono::milliseconds(20000)));
    hil::v1::Frame ack;
    auto* a = ack.mutable_hello_ack();
    a->set_protocol_version(hil::v1::PROTOCOL_VERSION_CURRENT);
    std::string refusal;
    if (hello.hello().protocol_version() != hil::v1::PROTOCOL_VERSION_CURRENT) {
      refusal = "protocol version " + std::to_string(hello.hello().protocol_version()) + ", harness speaks " +
                std::to_string(hil::v1::PROTOCOL_VERSION_CURRENT);
    } else if (hello.hello().kind() != node.kind) {
      refusal = "node kind " + std::to_string(hello.hello().kind()) + " on the link for '" + node.name + "'";
    }
    a->set_accepted(refusal.empty());
    a->set_reason(refusal);
    send(node, ack);
    if (!refusal.empty()) throw NodeFailure(node.name, 0, "node '" + node.name + "' refused: " + refusal);
  }

  // Throws a NodeFailure for `node`, or else for any other node not yet told to stop, whose process has
  // ended: a node that died while the harness waits on another (the device waits on the rig's inputs)
  // is named, not the one that waits on it.
  //
  // A node that has already answered the quantum `node` works on (the rig, a quantum ahead) gave `node`
  // everything it needs: its death is named when its own answer is awaited, so that the quanta a failed
  // run records do not depend on which exit the harness saw first. Should `node` still wait on it after
  // all (a message lost with the dying process), it is named once kAheadNodeGrace has passed.
  void check_alive(Node& node) {
    check_exited(node);
    for (auto& other : nodes_) {
      if (&other == &node || other.stopping) continue;
      if (other.t_reached_ns > node.t_reached_ns && other.process) {
        if (!other.process->poll()) continue;
        if (!other.seen_ended) other.seen_ended = Clock::now();
        if (Clock::now() - *other.seen_ended < kAheadNodeGrace) continue;
      }
      check_exited(other);
    }
  }

  // A process node told to stop that has exited with status 0.
  static bool stopped_cleanly(Node& node) {
    if (!node.stopping || !node.process) return false;
    const auto status = node.process->poll();
    return status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0;
  }

  void check_exited(Node& node) {
    if (!node.process) return;
    const auto status = node.process->poll();
    if (!status) return;
    std::string what = "node '" + node.name + "' (pid " + std::to_string(node.process->pid()) + ") " + describe_exit(*status) +
                       " at virtual time " + seconds_text(node.t_reached_ns);
    // Its last word, if it left one (an Error frame sent before exiting).
    try {
      while (auto frame = node.link->receive(0ms)) {
        if (frame->has_error()) what += "; it reported: " + frame->error().what();
      }
    } catch (const hil::transport::TransportError&) {
    }
    node.stopping = true;  // reported once
    throw NodeFailure(node.name, node.t_reached_ns, what);
  }

  void reap(Node& node, std::chrono::milliseconds grace) {
    if (node.process && !node.process->wait_for(grace)) node.process->kill_and_reap();
  }

  void tear_down() {
    for (auto& node : nodes_) {
      if (node.process) node.process->kill_and_reap();
    }
    for (auto& node : parents_) {
      if (node.process) node.process->kill_and_reap();
    }
    bool threads = false;
    for (auto& node : nodes_) threads = threads || node.thread.joinable();
    if (threads) {
      // In-process nodes leave their blocking receives when the context shuts down. A node that already
      // finished has closed its socket; the others close theirs on the way out.
      for (auto& node : nodes_) node.link.reset();
      context_.shutdown();
      for (auto& node : nodes_) {
        if (node.thread.joinable()) node.thread.join();
      }
    }
  }

  const Scenario& scenario_;
  const RunOptions& options_;
  std::chrono::milliseconds timeout_;
  hil::transport::Context context_;          // destroyed last: every link of it is gone by then
  std::optional<hil::transport::ScratchDir> scratch_;
  std::array<Node, 3> nodes_;
  std::vector<Node> parents_;  // nodes forked at some quantum, waiting for the run's end
  int forks_ = 0;
  nlohmann::json links_before_fork_;  // a branch's process: the parent's frames up to the branch
};


// Truth rows of truth.csv, decimated from the rig's analog grid.
class TruthRecorder {
 public:
  explicit TruthRecorder(const OutputFolder& folder) {
    if (!folder.enabled()) return;
    csv_ = CsvWriter(folder.file("truth.csv"),
                     {"t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz", "roll_deg", "pitch_deg", "yaw_deg",
                      "omega_x_rad_s", "omega_y_rad_s", "omega_z_rad_s", "alpha_x_rad_s2", "alpha_y_rad_s2",
                      "alpha_z_rad_s2", "f_x_m_s2", "f_y_m_s2", "f_z_m_s2", "temperature_c"});
  }
  // One row per sample of the batch's pose grid (the scenario's truth rate).
  void record(const hil::v1::RigStateBatch& batch, Receiver& receiver) {
    for (uint32_t j = 0; j < batch.pose_sample_count(); ++j) {
      const int64_t t_ns = batch.pose_t_first_ns() + static_cast<int64_t>(j) * batch.pose_sample_period_ns();
      const auto i = static_cast<uint32_t>((t_ns - batch.t_first_ns()) / batch.sample_period_ns());
      receiver.add_truth(batch, i);
      if (!csv_.is_open()) continue;
      const int k = static_cast<int>(i), p = static_cast<int>(j);
      csv_.add(static_cast<double>(t_ns) * 1e-9);
      for (int a = 0; a < 3; ++a) csv_.add(batch.position_m(3 * p + a));
      const double w = batch.orientation_wxyz(4 * p), x = batch.orientation_wxyz(4 * p + 1),
                   y = batch.orientation_wxyz(4 * p + 2), z = batch.orientation_wxyz(4 * p + 3);
      csv_.add(w).add(x).add(y).add(z);
      // Z-Y-X yaw-pitch-roll of the quaternion (docs/motion-rig.md).
      constexpr double kDeg = 180.0 / 3.14159265358979323846;
      csv_.add(std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)) * kDeg);
      csv_.add(std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0)) * kDeg);
      csv_.add(std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)) * kDeg);
      for (int a = 0; a < 3; ++a) csv_.add(batch.angular_velocity_rad_s(3 * k + a));
      for (int a = 0; a < 3; ++a) csv_.add(batch.angular_acceleration_rad_s2(3 * k + a));
      for (int a = 0; a < 3; ++a) csv_.add(batch.specific_force_m_s2(3 * k + a));
      csv_.add(batch.temperature_c(k));
      csv_.end_row();
    }
    record_poses(batch);
  }
  void close() { csv_.close(); }
  const TruthPoses& poses() const { return poses_; }

 private:
  void record_poses(const hil::v1::RigStateBatch& batch) {
    for (uint32_t j = 0; j < batch.pose_sample_count(); ++j) {
      const int p = static_cast<int>(j);
      TruthPose pose;
      pose.t_s = static_cast<double>(batch.pose_t_first_ns() + static_cast<int64_t>(j) * batch.pose_sample_period_ns()) * 1e-9;
      pose.orientation = Eigen::Quaterniond(batch.orientation_wxyz(4 * p), batch.orientation_wxyz(4 * p + 1),
                                            batch.orientation_wxyz(4 * p + 2), batch.orientation_wxyz(4 * p + 3));
      pose.position_m = Eigen::Vector3d(batch.position_m(3 * p), batch.position_m(3 * p + 1), batch.position_m(3 * p + 2));
      poses_.append(pose);
    }
  }
  CsvWriter csv_;
  SpilledTruthPoses poses_;  // on disk: a long run's truth is far larger than its decoded scans
};

// The reconstruction from the decoded stream against the truth (summary "pose", pose.csv, pose.svg/png).
// A run too short to reconstruct, or a reconstruction that fails, is reported, never fatal to the run.
using hil::reconstruction::Interpolation;

// The golden twin's pose, when this run's reconstruction would only recompute it: samples.csv holds every
// decoded scan (its time, sequence and codes, times and codes exact in text) and truth.csv every truth
// pose (doubles in round-trip text), which with the scenario's pose options (a twin differs only in its
// faults) are the reconstruction's whole input. The same bytes are then the same pose, bit for bit.
// Whether two files hold the same bytes, read a block at a time (a long run's truth.csv is hundreds of MB).
bool same_bytes(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec_a, ec_b;
  const auto size_a = std::filesystem::file_size(a, ec_a), size_b = std::filesystem::file_size(b, ec_b);
  if (ec_a || ec_b || size_a != size_b) return false;
  std::ifstream in_a(a, std::ios::binary), in_b(b, std::ios::binary);
  std::vector<char> block_a(1 << 16), block_b(1 << 16);
  while (in_a && in_b) {
    in_a.read(block_a.data(), static_cast<std::streamsize>(block_a.size()));
    in_b.read(block_b.data(), static_cast<std::streamsize>(block_b.size()));
    if (in_a.gcount() != in_b.gcount() ||
        !std::equal(block_a.begin(), block_a.begin() + in_a.gcount(), block_b.begin())) {
      return false;
    }
  }
  return in_a.eof() && in_b.eof();
}

std::optional<nlohmann::json> twin_pose_for_same_input(const std::filesystem::path& twin_dir, const OutputFolder& folder) {
  for (const char* input : {"samples.csv", "truth.csv"}) {
    if (!same_bytes(twin_dir / input, folder.file(input))) return std::nullopt;
  }
  const auto twin_summary = nlohmann::json::parse(read_file(twin_dir / "summary.json"), nullptr, false);
  if (!twin_summary.is_object() || !twin_summary.contains("pose")) return std::nullopt;
  nlohmann::json pose = twin_summary["pose"];
  // What the twin's plots and interruptions added; this run has no plots (the caller checks).
  pose.erase("png");
  pose.erase("files");
  return pose;
}

// RunOptions::pose_twin_dir: the twin's pose.csv and summary "pose" when its input is this run's; false
// when the run has to reconstruct its own.
bool took_twin_pose(const std::filesystem::path& twin_dir, const OutputFolder& folder, bool plots,
                    nlohmann::json& summary, RunPhases& phases) {
  if (twin_dir.empty() || plots || !folder.enabled()) return false;
  const auto start = Clock::now();
  auto pose = twin_pose_for_same_input(twin_dir, folder);
  if (!pose) return false;
  if (std::filesystem::exists(twin_dir / "pose.csv")) std::filesystem::copy_file(twin_dir / "pose.csv", folder.file("pose.csv"));
  (*pose)["from_twin"] = "the decoded scans and the truth are the golden twin's, byte for byte: its pose";
  summary["pose"] = std::move(*pose);
  phases.reconstruction_s = std::chrono::duration<double>(Clock::now() - start).count();
  return true;
}

void report_pose(const Scenario& scenario, const Receiver& receiver, const TruthRecorder& truth,
                 const std::vector<TruthPose>& vicon, const OutputFolder& folder, nlohmann::json& summary,
                 RunPhases& phases, bool plots, const std::filesystem::path& pose_twin_dir) {
  if (took_twin_pose(pose_twin_dir, folder, plots, summary, phases)) return;
  // With the virtual VICON on, it is the reference, as the paper's clinical validation compared the unit
  // with its stereophotogrammetry (II.D); otherwise the rig's truth.
  const HeldTruthPoses vicon_poses(vicon);
  const TruthPoses& reference = vicon.empty() ? truth.poses() : vicon_poses;
  if (receiver.decoded_scans() < 2 || reference.size() == 0) {
    summary["pose"] = {{"error", "too few decoded scans to reconstruct"}};
    return;
  }
  PoseComparisonOptions options;
  options.lag_s = receiver.filter_lag_s();
  options.gravity_m_s2 = scenario.rig.gravity_m_s2();
  options.reconstruction.interpolation = scenario.interpolation == "linear"            ? Interpolation::linear
                                         : scenario.interpolation == "zero_order_hold" ? Interpolation::zero_order_hold
                                                                                        : Interpolation::cubic_spline;
  options.reconstruction.stop_requested = analysis_stop_requested;
  options.displacement_candidates = scenario.displacement_candidates;
  std::optional<PoseOutputs> outputs;
  try {
    if (!scenario.calibration_file.empty()) {
      const LoadedCalibration calibration = load_calibration_file(scenario.calibration_file);
      options.accelerometer = calibration.accelerometer;
      options.gyroscope = calibration.gyroscope;
      options.calibration_source = scenario.calibration_file.filename().string();
    }
    // pose.csv is written row by row as the reconstruction goes (nothing of the trajectory is held);
    // a reconstruction that does not reach its end removes it.
    outputs.emplace(folder.enabled() ? folder.file("pose.csv") : std::filesystem::path(), plots);
    const auto reconstruction_start = Clock::now();
    // The decoded scans go from the receiver's scratch file to the reconstruction's, never held whole.
    const DecodedScans scans = [&](const DecodedScanVisitor& visit) { receiver.for_each_decoded_scan(visit); };
    summary["pose"] = compare_pose(scans, reference, options, [&](const ComparedPose& p) { outputs->add(p); });
    outputs->close_csv();
    const auto outputs_start = Clock::now();
    phases.reconstruction_s = std::chrono::duration<double>(outputs_start - reconstruction_start).count();
    // Measured on every way out of the pose's outputs.
    struct OutputsClock {
      RunPhases& phases;
      RunPhases::Clock::time_point start;
      ~OutputsClock() { phases.pose_outputs_s = std::chrono::duration<double>(Clock::now() - start).count(); }
    } outputs_clock{phases, outputs_start};
    summary["pose"]["reference"] = vicon.empty() ? "truth" : "vicon";
    if (!folder.enabled()) return;
    if (analysis_stop_requested()) {
      summary["pose"]["files"] = "pose.csv only: the run was interrupted";
      return;
    }
    if (!plots) return;
    const auto svg = folder.file("pose.svg");
    outputs->write_plot(svg, scenario.name + ", seed " + std::to_string(scenario.seed) + ": reconstructed pose against the truth");
    if (const auto tool = find_on_path("rsvg-convert")) {
      if (const auto warning = svg_to_png_or_warning(*tool, svg, folder.file("pose.png"))) {
        summary["pose"]["png"] = "not written: " + *warning;
        summary["warnings"].push_back("pose.png not written: " + *warning);
      }
    } else {
      summary["pose"]["png"] = "not written: rsvg-convert (Debian package librsvg2-bin) not found";
    }
  } catch (const hil::reconstruction::ReconstructionInterrupted& e) {
    if (outputs) outputs->abandon_csv();
    summary["pose"] = {{"error", std::string("interrupted: ") + e.what()}};
  } catch (const std::exception& e) {
    if (outputs) outputs->abandon_csv();
    summary["pose"] = {{"error", e.what()}};
  }
}

// ---- The firmware's side of a run: its NVM image and the downlink (docs/firmware.md). ----

// The file the firmware's host HAL maps its NVM to: nvm.bin in the run's folder (or a scratch file when
// the run writes no folder), prepared from the scenario's `firmware.nvm`. "missing" leaves no file: the
// NVM then reads erased.
class NvmFile {
 public:
  NvmFile(const Scenario& scenario, const OutputFolder& folder, nlohmann::json& summary) {
    if (folder.enabled()) {
      path_ = folder.file("nvm.bin");
    } else {
      path_ = std::filesystem::temp_directory_path() / ("hil-nvm-" + std::to_string(::getpid()) + "-" +
                                                        std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".bin");
      scratch_ = true;
    }
    const auto& fw = scenario.firmware;
    std::vector<std::uint8_t> image;
    std::string source;
    switch (fw.nvm) {
      case FirmwareScenario::Nvm::profile:
      case FirmwareScenario::Nvm::corrupt:
        image = serialise_nvm(nvm_contents_from_profile(scenario.profile, !fw.thermal_zeroing));
        source = fw.thermal_zeroing ? "profile" : "profile, thermal offsets zero";
        if (fw.nvm == FirmwareScenario::Nvm::corrupt) {
          image[200] ^= 0x10;  // one bit of the thermal table: the CRC-32 no longer matches
          source = "corrupt (" + source + " with bit 4 of byte 200 flipped)";
        }
        break;
      case FirmwareScenario::Nvm::missing:
        source = "missing (erased flash)";
        break;
      case FirmwareScenario::Nvm::file: {
        std::ifstream in(fw.nvm_file, std::ios::binary);
        image.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        source = fw.nvm_file.string();
        break;
      }
    }
    std::filesystem::remove(path_);
    if (!image.empty()) write_file(path_, std::string(image.begin(), image.end()));
    summary["nvm"] = {{"source", source}, {"thermal_zeroing", fw.thermal_zeroing}, {"image_bytes", image.size()}};
  }
  ~NvmFile() {
    if (scratch_) {
      std::error_code ignored;
      std::filesystem::remove(path_, ignored);
    }
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool scratch_ = false;
};

void configure_firmware_extras(hil::v1::FirmwareConfig& config, const Scenario& scenario, const NvmFile& nvm) {
  config.set_nvm_file(std::filesystem::absolute(nvm.path()).string());
  config.set_battery_mv(static_cast<uint32_t>(std::llround(scenario.firmware.battery_v * 1000.0)));
}

void forward_acks(Receiver& receiver, Downlink& downlink) {
  for (const auto& [ack, t_us] : receiver.take_acks()) downlink.on_ack(ack, t_us);
}

nlohmann::json reset_json(const hil::v1::FirmwareReset& reset) {
  return {{"t_s", static_cast<double>(reset.t_ns()) * 1e-9},
          {"cause", reset.cause() == hil::v1::FirmwareReset::CAUSE_WATCHDOG    ? "watchdog"
                    : reset.cause() == hil::v1::FirmwareReset::CAUSE_BROWN_OUT ? "brown_out"
                                                                               : "software"}};
}

// What the firmware sent: radio.bin (checked as it is written), its hash, and its packets and counters
// decoded at the source.
class UartRecord {
 public:
  explicit UartRecord(const OutputFolder& folder) {
    if (!folder.enabled()) return;
    file_ = folder.file("radio.bin");
    radio_bin_.open(file_, std::ios::binary);
    if (!radio_bin_) throw std::runtime_error("cannot write " + file_.string());
  }
  void record(const hil::v1::FirmwareOutput& out) {
    for (const auto& reset : out.resets()) resets_.push_back(reset_json(reset));
    rx_overruns_ += out.uart_rx_overrun_bytes();
    lost_at_reset_ += out.uart_bytes_lost_at_reset();
    for (const auto& chunk : out.uart()) {
      if (radio_bin_.is_open()) {
        radio_bin_.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
        // Fail at the first lost byte, not after simulating the rest of the run.
        if (!radio_bin_) throw std::runtime_error("writing " + file_.string() + " failed (disk full?)");
      }
      sha_.update(chunk.data());
      decoder_.feed(std::span(reinterpret_cast<const uint8_t*>(chunk.data().data()), chunk.data().size()));
      bytes_ += chunk.data().size();
    }
    // Only the counters and the last sequence number are used: the decoded packets are dropped at
    // once, or they would grow with the run (about 6 kB per device second).
    decoder_.take_packets();
    rejected_ += out.uart_bytes_rejected();
  }
  // The last sequence number the firmware put on the UART, if it sent anything.
  std::optional<uint16_t> last_sequence_sent() const { return decoder_.last_sequence(); }
  void close() {
    decoder_.finish();
    decoder_.take_packets();
    if (!radio_bin_.is_open()) return;
    radio_bin_.close();
    if (!radio_bin_) throw std::runtime_error("writing " + file_.string() + " failed (disk full?)");
  }
  // "radio": sent against received, each loss counted where it happened.
  // Called once, after close(): it finalises the hash.
  void report(const RadioCounters& got, nlohmann::json& summary) {
    const RadioCounters& sent = decoder_.counters();
    // Sequence numbers missing at the source are packets the firmware dropped (its TX queue was full);
    // the ones missing only at the receiver were lost on the link (modem overflow, CRC rejects).
    // Those sent after the last packet received count too (missing_at_end); nothing received: all lost.
    const uint64_t missing = got.sequence_gaps + got.missing_at_end;
    const uint64_t lost_on_link = got.packets_ok == 0 ? sent.packets_ok
                                  : missing >= sent.sequence_gaps ? missing - sent.sequence_gaps : 0;
    summary["radio"] = {
        {"packets_sent", sent.packets_ok},
        {"packets_received", got.packets_ok},
        {"packets_lost", lost_on_link},
        {"packets_lost_after_last_received", got.packets_ok == 0 ? sent.packets_ok : got.missing_at_end},
        {"link_status", lost_on_link + got.crc_rejected + got.header_rejected == 0 ? "clean" : "lossy"},
        {"reboots_seen", got.reboots},
        {"packets_dropped_in_firmware", sent.sequence_gaps},
        {"crc_rejected", got.crc_rejected},
        {"header_rejected", got.header_rejected},
        {"sequence_gaps", got.sequence_gaps},
        {"duplicates", got.duplicates},
        {"bytes_sent", bytes_},
        {"bytes_received", got.bytes_in},
        {"bytes_skipped", got.bytes_skipped},
        {"uart_bytes_rejected", rejected_},
        {"radio_bin_sha256", sha_.hex()},
        // sent = delivered + counted lost, at this hop.
        {"accounted", sent.packets_ok == got.packets_ok + lost_on_link}};
    if (lost_on_link > 0) {
      summary["warnings"].push_back("radio: " + std::to_string(lost_on_link) + " of " + std::to_string(sent.packets_ok) +
                                    " packets lost on the link (" + std::to_string(summary["radio"]["packets_lost_after_last_received"].get<uint64_t>()) +
                                    " after the last one received)");
    }
  }
  void report_resets(nlohmann::json& summary) const {
    summary["firmware_resets"] = resets_;
    summary["radio"]["uart_rx_overrun_bytes"] = rx_overruns_;
    summary["radio"]["uart_bytes_lost_at_reset"] = lost_at_reset_;
  }

 private:
  std::filesystem::path file_;
  std::ofstream radio_bin_;
  Sha256 sha_;
  RadioDecoder decoder_;
  uint64_t bytes_ = 0, rejected_ = 0, rx_overruns_ = 0, lost_at_reset_ = 0;
  nlohmann::json resets_ = nlohmann::json::array();
};

// The summary's head: the run's identity and its random streams.
nlohmann::json summary_head(const Scenario& scenario, const RunOptions& options) {
  return {{"scenario", scenario.name},
          {"scenario_file", options.scenario_file_label.empty() ? scenario.file.string() : options.scenario_file_label},
          {"seed", scenario.seed},
          {"device_profile", scenario.profile.name()},
          {"transport", std::string(hil::transport::to_string(options.transport))},
          {"quantum_ns", scenario.quantum_ns},
          {"random",
           {{"generator", "xoshiro256** seeded through splitmix64 from (seed, stream); normals by a 256-layer ziggurat"},
            {"seed", scenario.seed},
            {"streams", "sensor noise of mux input m: 0x414E414C00000000 + m; sensor errors: 0x53454E5300000000 + m; "
                        "chain tolerances: 0x454C454300000000 + m; ADC errors: 0x4144434500000000; aperture jitter: "
                        "0x4A49545400000000; oven stage i's direction (direction: per_trial): 0x4F56454E00000000 + i"}}}};
}

// The error values this trial drew (the device's Ready), so that it can be replayed and analysed.
void report_drawn_errors(const hil::v1::Ready& ready, nlohmann::json& summary) {
  nlohmann::json drawn = nlohmann::json::array();
  for (const auto& e : ready.sensor_errors()) {
    drawn.push_back({{"name", e.name()},
                     {"offset_unit", e.offset_unit()},
                     {"sensitivity_error", e.sensitivity_error()},
                     {"misalignment_rad", e.misalignment_rad()},
                     {"sensitive_axis", std::vector<double>(e.sensitive_axis().begin(), e.sensitive_axis().end())},
                     {"thermal_offset_unit_per_c", e.thermal_offset_unit_per_c()},
                     {"cross_axis", std::vector<double>(e.cross_axis().begin(), e.cross_axis().end())},
                     {"position_m", std::vector<double>(e.position_m().begin(), e.position_m().end())},
                     {"rng_stream", e.rng_stream()}});
  }
  summary["sensor_errors"] = drawn;
  nlohmann::json chains = nlohmann::json::array();
  for (const auto& e : ready.chain_errors()) {
    chains.push_back({{"name", e.name()},
                      {"amplifier_offset_v", e.amplifier_offset_v()},
                      {"amplifier_gain_error", e.amplifier_gain_error()},
                      {"filter_cutoff_hz", e.filter_cutoff_hz()},
                      {"filter_q", e.filter_q()},
                      {"rng_stream", e.rng_stream()}});
  }
  summary["chain_errors"] = chains;
  const auto& adc = ready.adc_errors();
  summary["adc_errors"] = {{"offset_lsb", adc.offset_lsb()},
                           {"gain_error", adc.gain_error()},
                           {"reference_error", adc.reference_error()},
                           {"inl_bow_lsb", adc.inl_bow_lsb()},
                           {"max_abs_inl_lsb", adc.max_abs_inl_lsb()},
                           {"max_abs_dnl_lsb", adc.max_abs_dnl_lsb()},
                           {"rng_stream", adc.rng_stream()}};
}

// "device": the device's counters at the end of the run.
nlohmann::json device_json(const hil::v1::DeviceCounters& c) {
  return {{"adc_scans", c.adc_scans()},
          {"adc_overruns", c.adc_overruns()},
          {"adc_clock_cycles", c.adc_clock_cycles()},
          {"analog_steps", c.analog_steps()},
          {"saturated_samples", c.saturated_samples()},
          {"unit_temperature_c", c.unit_temperature_c()},
          {"saturated_by_channel", std::vector<uint64_t>(c.saturated_by_channel().begin(), c.saturated_by_channel().end())},
          {"over_range_by_channel", std::vector<uint64_t>(c.over_range_by_channel().begin(), c.over_range_by_channel().end())},
          {"dac_writes", c.dac_writes()},
          {"modem_uart_bytes_in", c.uart_bytes_in()},
          {"modem_radio_bytes_out", c.radio_bytes_out()},
          {"modem_overflow_bytes", c.modem_overflow_bytes()},
          {"modem_bytes_queued", c.modem_bytes_queued()},
          {"downlink_bytes_in", c.downlink_bytes_in()},
          {"downlink_bytes_out", c.downlink_bytes_out()}};
}

// A warning for each chain whose reading was clipped, by its sensor (the motion or the temperature went
// beyond what it measures) or by its amplifier's rails: the samples then understate the input, which
// explains a large error better than the error itself does.
void add_clipping_warnings(const hil::v1::DeviceProfile& profile, const hil::v1::DeviceCounters& c, nlohmann::json& summary) {
  const uint64_t steps = c.analog_steps();
  auto share = [steps](uint64_t n) {
    std::ostringstream s;
    s << n << " of " << steps << " analog steps (" << std::fixed << std::setprecision(1)
      << (steps > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(steps) : 0.0) << " %)";
    return s.str();
  };
  for (int i = 0; i < profile.channels_size(); ++i) {
    const auto& channel = profile.channels(i);
    const bool gyro = channel.kind() == hil::v1::CHANNEL_KIND_GYROSCOPE;
    const double to_shown = gyro ? 180.0 / std::numbers::pi : 1.0;  // gyroscope ranges are in rad/s
    const char* unit = gyro ? "deg/s" : channel.kind() == hil::v1::CHANNEL_KIND_ACCELEROMETER ? "m/s²" : "°C";
    if (i < c.over_range_by_channel_size() && c.over_range_by_channel(i) > 0) {
      std::ostringstream range;
      range << std::setprecision(4) << "[" << channel.range_min_unit() * to_shown << ", "
            << channel.range_max_unit() * to_shown << "] " << unit;
      summary["warnings"].push_back(channel.name() + ": input beyond the sensor's measuring range " + range.str() +
                                    " in " + share(c.over_range_by_channel(i)) + ": its samples are clamped there");
    }
    if (i < c.saturated_by_channel_size() && c.saturated_by_channel(i) > 0) {
      summary["warnings"].push_back(channel.name() + ": amplifier output at a rail in " + share(c.saturated_by_channel(i)));
    }
  }
}

// Everything a run records while it steps: the PC side, the truth and the firmware's output.
struct RunRecord {
  RunRecord(const Scenario& scenario, const RunOptions& options, const OutputFolder& folder)
      : routed(route_faults(scenario, options.faults)),
        faults(scenario),
        receiver(scenario.profile, folder.enabled() ? folder.file("samples.csv") : std::filesystem::path(), options.plots),
        truth(folder),
        rig_outputs(scenario, folder.enabled() && scenario.vicon ? folder.file("vicon.csv") : std::filesystem::path()),
        uart(folder),
        downlink(scenario.firmware.commands, scenario.profile, scenario.firmware.retransmission),
        link(scenario.radio_channel, scenario.seed, 10'000'000'000ll / scenario.profile.radio_bit_rate_bps(),
             folder.enabled() ? folder.file("radio.pcapng") : std::filesystem::path()) {
    link.add_faults(routed.radio);
  }
  RoutedFaults routed;                // the scenario's faults by the part that applies each
  FaultLedger faults;                 // their confirmations
  Receiver receiver;
  TruthRecorder truth;
  RigOutputs rig_outputs;
  UartRecord uart;
  Downlink downlink;
  RadioLink link;                     // the channel between the modem and the PC, and radio.pcapng
  hil::v1::DeviceOutput last_device;  // its counters are the device's at the end
  hil::v1::FirmwareOutput firmware_out;  // the firmware's output of the last quantum, for the device's next
  int64_t t_ns = 0;                   // virtual time reached by every node
  int64_t device_t_ns = 0;            // reached by the device (ahead of t_ns while the firmware steps)
  // RunOptions::fork_nodes_at_ns: when the nodes fork, and what each clone is given (its faults, its files).
  struct ForkPlan {
    int64_t t_ns = 0;
    hil::v1::Fork rig, device, firmware;
  };
  std::optional<ForkPlan> fork;
  std::optional<hil::v1::RigStateBatch> truth_pending;  // the rig's last batch, until its quantum is complete

  void record_truth_pending() {
    if (!truth_pending) return;
    truth.record(*truth_pending, receiver);
    rig_outputs.record(*truth_pending);
    truth_pending.reset();
  }

  // The radio channel's confirmations due by now.
  void take_radio_fault_reports() {
    std::vector<hil::v1::FaultApplied> reports;
    link.take_fault_reports(t_ns, reports);
    faults.record("radio channel", reports);
  }
};

// What each node's clone is given when the run forks at `t_ns` (RunOptions::fork_nodes_at_ns): the
// faults its Configure went without, and the files it writes on.
RunRecord::ForkPlan plan_forks(const RoutedFaults& routed, int64_t t_ns, const std::string& rig_frames_file,
                               const std::string& nvm_file) {
  RunRecord::ForkPlan plan;
  plan.t_ns = t_ns;
  auto faults_of = [&](const std::string& node, hil::v1::Fork& fork) {
    hil::v1::Configure carrier;
    add_node_faults(routed, node, carrier);
    fork.mutable_faults()->Swap(carrier.mutable_faults());
    fork.mutable_injected_faults()->Swap(carrier.mutable_injected_faults());
  };
  faults_of("rig", plan.rig);
  faults_of("device", plan.device);
  faults_of("firmware", plan.firmware);
  plan.rig.set_record_frames_file(rig_frames_file);
  plan.firmware.set_nvm_file(nvm_file);
  return plan;
}

// Configures the three nodes (the device first: it binds the endpoint on which the rig then sends it the
// sensor inputs) and records what the device drew and what the firmware did while booting.
void configure_nodes(Coordinator& run, const Scenario& scenario, const RunOptions& options, const OutputFolder& folder,
                     const NvmFile& nvm_file, RunRecord& record, nlohmann::json& summary) {
  auto configure = [&](Node& node, hil::v1::Frame frame) {
    // A run forked at some quantum gives its nodes their faults with the Fork (fork_the_nodes).
    if (!options.fork_nodes_at_ns) add_node_faults(record.routed, node.name, *frame.mutable_configure());
    run.send(node, frame);
  };
  hil::v1::Frame device;
  *device.mutable_configure()->mutable_device()->mutable_profile() = scenario.profile;
  device.mutable_configure()->mutable_device()->set_seed(scenario.seed);
  device.mutable_configure()->mutable_device()->set_input_bind_endpoint(run.fresh_endpoint("device-input"));
  if (options.trace) *device.mutable_configure()->mutable_device()->mutable_waveform_trace() = waveform_trace_config(*options.trace);
  configure(run.device(), device);
  const hil::v1::Frame device_ready = run.await(run.device(), hil::v1::Frame::kReady);
  check_rejected_faults(scenario, "device", device_ready.ready());
  report_drawn_errors(device_ready.ready(), summary);

  hil::v1::Frame rig;
  auto* rig_config = rig.mutable_configure()->mutable_rig();
  *rig_config = scenario.rig;
  rig_config->set_device_input_endpoint(device_ready.ready().input_endpoint());
  rig_config->set_duration_ns(static_cast<int64_t>(std::llround(scenario.duration_s * 1e9)));
  rig_config->set_trajectory_cache_dir(options.rig_cache_dir.string());
  if (scenario.record_rig_frames && folder.enabled()) {
    rig_config->set_record_frames_file(std::filesystem::absolute(folder.file("rig_frames.bin")).string());
  }
  configure(run.rig(), rig);

  hil::v1::Frame firmware;
  auto* firmware_config = firmware.mutable_configure()->mutable_firmware();
  firmware_config->set_uart_baud(scenario.profile.uart_baud());
  firmware_config->set_adc_channels(7);
  configure_firmware_extras(*firmware_config, scenario, nvm_file);
  configure(run.firmware(), firmware);
  if (options.fork_nodes_at_ns) {
    record.fork = plan_forks(record.routed, *options.fork_nodes_at_ns, rig_config->record_frames_file(),
                             firmware_config->nvm_file());
  }

  run.await(run.rig(), hil::v1::Frame::kReady);
  hil::v1::Frame firmware_ready = run.await(run.firmware(), hil::v1::Frame::kReady);
  check_rejected_faults(scenario, "firmware", firmware_ready.ready());
  record.firmware_out = std::move(*firmware_ready.mutable_ready()->mutable_boot());
  record.faults.record("firmware", record.firmware_out.faults_applied());
  record.uart.record(record.firmware_out);
}

// Sends the device its quantum [record.t_ns, t_next): the firmware's outputs of the previous quantum and
// the downlink's bytes.
void send_device_step(Coordinator& run, int64_t t_next, RunRecord& record) {
  hil::v1::Frame device_frame;
  auto* step = device_frame.mutable_device_step();
  step->set_t_begin_ns(record.t_ns);
  step->set_t_end_ns(t_next);
  step->mutable_firmware()->Swap(&record.firmware_out);
  google::protobuf::RepeatedPtrField<hil::v1::RadioChunk> commands;
  record.downlink.fill(record.t_ns, t_next, commands);
  record.link.downlink(commands, t_next, *step->mutable_downlink());
  run.send(run.device(), device_frame);
}

// The rest of the quantum once the device has its frame: its answer, then the firmware's quantum. The
// harness's own work (the uplink, the receiver) is done while the firmware computes, not between one
// node's answer and the next one's frame.
void finish_device_and_firmware(Coordinator& run, int64_t t_next, RunRecord& record) {
  google::protobuf::RepeatedPtrField<hil::v1::RadioChunk> received;
  hil::v1::Frame device_reply = run.await(run.device(), hil::v1::Frame::kDeviceOutput);
  run.device().t_reached_ns = t_next;
  auto* device_out = device_reply.mutable_device_output();
  record.faults.record("device", device_out->faults_applied());
  record.device_t_ns = t_next;

  hil::v1::Frame firmware_frame;
  auto* fstep = firmware_frame.mutable_firmware_step();
  fstep->set_t_begin_ns(record.t_ns);
  fstep->set_t_end_ns(t_next);
  fstep->mutable_scans()->Swap(device_out->mutable_scans());
  fstep->mutable_uart_rx()->Swap(device_out->mutable_uart_rx());
  record.last_device.Swap(device_out);
  run.send(run.firmware(), firmware_frame);
  // The modem's bytes of this step come from the firmware's UART bytes of the previous quantum: later
  // steps bring none before this one's start. The acknowledgements go into the next quantum's downlink.
  record.link.uplink(record.last_device.radio(), record.t_ns, received);
  for (const auto& chunk : received) record.receiver.on_radio(chunk);
  forward_acks(record.receiver, record.downlink);
  hil::v1::Frame firmware_reply = run.await(run.firmware(), hil::v1::Frame::kFirmwareOutput);
  run.firmware().t_reached_ns = t_next;
  record.firmware_out.Swap(firmware_reply.mutable_firmware_output());
  record.faults.record("firmware", record.firmware_out.faults_applied());
  record.uart.record(record.firmware_out);
  record.t_ns = t_next;
  record.take_radio_fault_reports();
}

// Forks the three nodes at record.t_ns, a quantum boundary where none has a step pending, and goes on
// with the clones: the device's first, since the rig's clone sends its inputs to where that one bound.
void fork_the_nodes(Coordinator& run, const Scenario& scenario, RunRecord::ForkPlan& plan) {
  plan.device.set_device_input_endpoint(run.fresh_endpoint("device-input-" + std::to_string(plan.t_ns)));
  const hil::v1::Ready device = run.fork(run.device(), plan.device);
  check_rejected_faults(scenario, "device", device);
  plan.rig.set_device_input_endpoint(device.input_endpoint());
  run.fork(run.rig(), plan.rig);
  const hil::v1::Ready firmware = run.fork(run.firmware(), plan.firmware);
  check_rejected_faults(scenario, "firmware", firmware);
}

// What a run runs, copied at its start: a branch's process takes on its branch's inputs in their place
// (RunBranch), and every part of the run that reads them reads the branch's from then on.
struct RunInputs {
  Scenario scenario;
  RunOptions options;
  const BranchPlan* plan = nullptr;  // run_branches
  size_t next_branch = 0;            // the plan's next branch to fork
  std::optional<size_t> branch;      // in a branch's process: which one it is
  int report_fd = -1;                // ... and where it reports at its end
};

// What a branch's process takes over at its quantum besides the nodes: the inputs, the folder, the summary,
// and the clocks of the run's phases.
struct BranchSite {
  RunInputs& inputs;
  OutputFolder& folder;
  nlohmann::json& summary;
  RunPhases& phases;
};

bool branch_due(const RunInputs& in, int64_t t_ns) {
  return in.plan && !in.branch && in.next_branch < in.plan->branches.size() && in.plan->branches[in.next_branch].t_ns == t_ns;
}

// In a branch's process, at its quantum: lets go of the parent's nodes and folder, takes on the branch's
// inputs, and goes on with the clones that the parent asks its nodes for on this process's behalf (it
// sends the three Forks up `to_parent`, device first, and reads their clones' pids from `from_parent`).
void become_branch(Coordinator& run, RunRecord& record, BranchSite& site, int from_parent) {
  RunInputs& in = site.inputs;
  const RunBranch& branch = in.plan->branches[*in.branch];
  run.let_go_after_fork();
  site.folder.move_after_fork(branch.options.out_dir, branch.options.force);
  in.scenario = branch.scenario;
  in.options = branch.options;
  record.routed = route_faults(in.scenario, in.options.faults);
  site.summary.update(summary_head(in.scenario, in.options));
  // The branch's figures are its own: its wall and CPU clocks start here (a forked process's CPU count
  // starts at zero), its real-time factors count the device seconds from here.
  site.phases = RunPhases{};
  site.phases.device_start_ns = branch.t_ns;
  site.summary["branched_at_s"] = static_cast<double>(branch.t_ns) * 1e-9;
  const std::string rig_frames =
      in.scenario.record_rig_frames ? std::filesystem::absolute(site.folder.file("rig_frames.bin")).string() : "";
  RunRecord::ForkPlan plan = plan_forks(record.routed, branch.t_ns, rig_frames,
                                        std::filesystem::absolute(site.folder.file("nvm.bin")).string());
  Node* nodes[3] = {&run.device(), &run.rig(), &run.firmware()};
  hil::v1::Fork* forks[3] = {&plan.device, &plan.rig, &plan.firmware};
  const std::string input = run.fresh_endpoint("device-input-branch-" + std::to_string(::getpid()));
  plan.device.set_device_input_endpoint(input);
  plan.rig.set_device_input_endpoint(input);  // ipc: the endpoint the device's clone binds, exactly
  std::vector<hil::transport::Link> links;
  for (int i = 0; i < 3; ++i) {
    links.push_back(run.listen_for_clone(*nodes[i]));
    forks[i]->set_harness_endpoint(links.back().endpoint());
    forks[i]->set_harness_pid(static_cast<uint32_t>(::getpid()));
    if (!write_branch_record(in.report_fd, 'F', forks[i]->SerializeAsString())) {
      throw std::runtime_error("the run that forked this branch is gone");
    }
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::llround(in.options.node_timeout_s * 1000)) + 20s;
  try {
    for (int i = 0; i < 3; ++i) {
      const auto pid = read_branch_record(from_parent, deadline);
      if (!pid || pid->kind != 'P') throw std::runtime_error("the run that forked this branch did not fork its nodes");
      const hil::v1::Ready ready = run.adopt_clone(*nodes[i], std::move(links[i]), static_cast<pid_t>(std::stol(pid->bytes)));
      if (nodes[i] != &run.rig()) check_rejected_faults(in.scenario, nodes[i]->name, ready);  // the rig takes none
    }
  } catch (const NodeFailure& e) {
    throw std::runtime_error("the branch at " + seconds_text(branch.t_ns) + " could not take over the nodes' clones: " + e.what());
  }
}

// The forking run's side of a branch: relays the branch's Forks to this run's nodes and their clones'
// pids back, then waits for the branch's report and its end, within the plan's wall limit.
BranchEnd serve_branch(Coordinator& run, pid_t pid, int to_branch, int from_branch, double limit_s) {
  ChildProcess branch = ChildProcess::adopt(pid);  // killed and reaped if this run's nodes fail below
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::llround(limit_s * 1000));
  Node* nodes[3] = {&run.device(), &run.rig(), &run.firmware()};
  size_t forked = 0;
  BranchEnd end;
  try {
    while (auto message = read_branch_record(from_branch, deadline)) {
      if (message->kind == 'F' && forked < 3) {
        hil::v1::Fork fork;
        if (!fork.ParseFromString(message->bytes)) throw std::runtime_error("the branch sent a malformed Fork");
        const pid_t clone = run.request_fork(*nodes[forked++], std::move(fork));
        write_branch_record(to_branch, 'P', std::to_string(clone));  // a branch gone by now: its end says why
      } else if (message->kind == 'R') {
        end.report = std::move(message->bytes);
      } else if (message->kind == 'E') {
        end.failure = std::move(message->bytes);
      } else {
        throw std::runtime_error(std::string("the branch sent a message of kind '") + message->kind + "'");
      }
    }
  } catch (const NodeFailure&) {
    throw;
  } catch (const std::exception& e) {
    end.report.reset();
    end.failure = Clock::now() >= deadline ? "the branch ran longer than its limit of " + format_number(limit_s) +
                                                 " s (wall) and was killed"
                                           : e.what();
    branch.kill_and_reap();
    return end;
  }
  auto status = branch.wait_for(5s);
  if (!status) status = branch.kill_and_reap();
  if (!end.report && end.failure.empty()) end.failure = "the branch's harness " + describe_exit(*status) + " before it reported";
  return end;
}

// Forks this process at a quantum boundary for branch `index`. In the branch's process: takes on the
// branch and returns true. In this one: serves the branch until it ends, reports it, returns false.
bool branch_off(Coordinator& run, RunRecord& record, BranchSite& site, size_t index) {
  Pipe to_branch, from_branch;
  std::cout.flush();  // nothing buffered is written twice
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    site.inputs.branch = index;
    site.inputs.report_fd = std::exchange(from_branch.write, -1);
    const int from_parent = std::exchange(to_branch.read, -1);
    to_branch.close_write();
    from_branch.close_read();
    become_branch(run, record, site, from_parent);
    ::close(from_parent);
    return true;
  }
  to_branch.close_read();
  from_branch.close_write();
  site.inputs.plan->on_branch_end(index, serve_branch(run, pid, to_branch.write, from_branch.read,
                                                      site.inputs.plan->branch_wall_limit_s));
  return false;
}

// The branches due at record.t_ns, one after the other. False in the forking run once its last branch
// has ended (nothing is left for it to do); true where the run goes on: in a branch's process, or before
// a later branch.
bool branch_here(Coordinator& run, RunRecord& record, BranchSite& site) {
  RunInputs& in = site.inputs;
  while (branch_due(in, record.t_ns)) {
    if (branch_off(run, record, site, in.next_branch++)) return true;
  }
  return !in.plan || in.branch || in.next_branch < in.plan->branches.size();
}

enum class LoopEnd { end_of_run, branches_done };

// The lockstep loop to the end of the run (or a stop request, or a forking run's last branch). The rig
// needs nothing from the others: its next quantum is computed while the device and the firmware work on
// this one.
LoopEnd step_to_the_end(Coordinator& run, RunRecord& record, BranchSite& site) {
  const Scenario& scenario = site.inputs.scenario;
  const int64_t end_ns = static_cast<int64_t>(std::llround(scenario.duration_s * 1e9));
  const int64_t quantum_ns = scenario.quantum_ns;
  auto rig_step = [&](int64_t begin, int64_t end) {
    hil::v1::Frame f;
    f.mutable_rig_step()->set_t_begin_ns(begin);
    f.mutable_rig_step()->set_t_end_ns(end);
    run.send(run.rig(), f);
  };
  bool rig_pending = false;  // a RigStep whose answer has not been read yet
  // The rig runs a quantum ahead, except into a fork or a branch: every node is between two quanta then.
  const int64_t fork_at_ns = record.fork ? record.fork->t_ns : -1;
  auto forks_at = [&](int64_t t_ns) { return t_ns == fork_at_ns || branch_due(site.inputs, t_ns); };
  if (record.t_ns < end_ns && !forks_at(record.t_ns)) {
    rig_step(0, std::min(quantum_ns, end_ns));
    rig_pending = true;
  }
  while (record.t_ns < end_ns && !stop_requested) {
    const int64_t t_next = std::min(record.t_ns + quantum_ns, end_ns);
    if (forks_at(record.t_ns)) {
      if (record.t_ns == fork_at_ns) fork_the_nodes(run, scenario, *record.fork);
      if (!branch_here(run, record, site)) return LoopEnd::branches_done;
      rig_step(record.t_ns, t_next);
      rig_pending = true;
    }
    send_device_step(run, t_next, record);
    // While the device computes: the truth of the quantum before, which is complete (every node answered
    // it), then the rig's answer (its sensor inputs went straight to the device) and its next quantum. The
    // truth goes first: a node that fails in this quantum can end the wait for the rig's answer, and a
    // quantum's truth is in the files or not whatever the order in which the answers came.
    record.record_truth_pending();
    hil::v1::Frame rig_frame = run.await(run.rig(), hil::v1::Frame::kRigState);
    rig_pending = false;
    if (const std::string problem = hil::transport::rig_batch_shape_problem(rig_frame.rig_state()); !problem.empty()) {
      throw NodeFailure(run.rig().name, record.t_ns, "node '" + run.rig().name + "' sent a malformed RigStateBatch: " + problem);
    }
    run.rig().t_reached_ns = t_next;
    if (t_next < end_ns && !forks_at(t_next)) {
      rig_step(t_next, std::min(t_next + quantum_ns, end_ns));
      rig_pending = true;
    }
    record.truth_pending.emplace();
    record.truth_pending->Swap(rig_frame.mutable_rig_state());
    finish_device_and_firmware(run, t_next, record);
  }
  record.record_truth_pending();
  if (rig_pending) run.await(run.rig(), hil::v1::Frame::kRigState);  // an interrupted run: the rig ran ahead
  return LoopEnd::end_of_run;
}

// The firmware's last bytes still have to cross the modem and the air.
void drain_the_modem(Coordinator& run, RunRecord& record) {
  hil::v1::Frame drain;
  drain.mutable_drain()->set_t_ns(record.t_ns);
  drain.mutable_drain()->mutable_firmware()->Swap(&record.firmware_out);
  run.send(run.device(), drain);
  hil::v1::Frame drained = run.await(run.device(), hil::v1::Frame::kDeviceOutput);
  record.faults.record("device", drained.device_output().faults_applied());
  google::protobuf::RepeatedPtrField<hil::v1::RadioChunk> received;
  record.link.uplink(drained.device_output().radio(), record.t_ns, received);
  for (const auto& chunk : received) record.receiver.on_radio(chunk);
  forward_acks(record.receiver, record.downlink);
  record.last_device.mutable_counters()->CopyFrom(drained.device_output().counters());
}

// Starts the nodes and runs them to the end; a node that fails is returned, not thrown, so that
// everything up to it is still reported. A forking run whose last branch has ended stops its nodes there.
std::optional<NodeFailure> run_the_nodes(const OutputFolder& folder, const NvmFile& nvm_file, RunRecord& record,
                                         BranchSite& site, LoopEnd& loop_end) {
  const Scenario& scenario = site.inputs.scenario;
  const RunOptions& options = site.inputs.options;
  std::optional<NodeFailure> failure;
  Coordinator run(scenario, options);
  try {
    run.start();
    configure_nodes(run, scenario, options, folder, nvm_file, record, site.summary);
    loop_end = step_to_the_end(run, record, site);
    if (loop_end == LoopEnd::end_of_run) drain_the_modem(run, record);
    run.stop_all();
  } catch (const NodeFailure& e) {
    failure.emplace(e);
  }
  site.summary["links"] = run.link_report();
  return failure;
}

// The earliest of the faults the nodes apply (the device's, the firmware's, a node's crash or hang), its
// start and its name in words; nullopt when there is none. What a fork or a branch must come before.
struct NodeFaultStart {
  int64_t start_ns = 0;
  std::string what;
};
std::optional<NodeFaultStart> earliest_node_fault(const RoutedFaults& routed) {
  std::optional<NodeFaultStart> first;
  auto consider = [&](int64_t start_ns, auto&& what) {
    if (!first || start_ns < first->start_ns) first = NodeFaultStart{start_ns, what()};
  };
  for (const auto* faults : {&routed.device, &routed.firmware}) {
    for (const auto& f : *faults) {
      consider(f.start_ns(), [&] { return "fault " + std::to_string(f.id()) + " (" + hil::v1::Fault::Kind_Name(f.kind()) + ")"; });
    }
  }
  for (const auto& f : routed.nodes) consider(f.fault.at_t_ns(), [&] { return "the " + f.node + " node's fault"; });
  return first;
}

// RunOptions::fork_nodes_at_ns must be a quantum boundary inside the run, before every fault a node
// applies (a device fault at the fork's instant would act on its grid point, the quantum before it).
void check_fork_point(const Scenario& scenario, const RunOptions& options) {
  if (!options.fork_nodes_at_ns) return;
  const int64_t t_ns = *options.fork_nodes_at_ns;
  const int64_t end_ns = static_cast<int64_t>(std::llround(scenario.duration_s * 1e9));
  if (options.transport == hil::transport::Kind::inproc) throw UsageError("in-process nodes cannot fork: use ipc or tcp");
  if (options.trace) throw UsageError("a run with a waveform trace cannot fork");
  if (t_ns <= 0 || t_ns >= end_ns || t_ns % scenario.quantum_ns != 0) {
    throw UsageError("fork time " + seconds_text(t_ns) + ": must be a multiple of the quantum (" +
                     seconds_text(scenario.quantum_ns) + ") inside the run (0, " + seconds_text(end_ns) + ")");
  }
  const auto first = earliest_node_fault(route_faults(scenario, options.faults));
  if (first && first->start_ns <= t_ns) {
    throw UsageError(first->what + " starts at " + seconds_text(first->start_ns) + ", not after the fork at " + seconds_text(t_ns));
  }
}

RunResult run_inputs(RunInputs& inputs) {
  const Scenario& scenario = inputs.scenario;  // a branch's process gives both its branch's values
  const RunOptions& options = inputs.options;
  check_fork_point(scenario, options);
  OutputFolder folder(options.out_dir, options.force);
  RunPhases phases;
  RunRecord record(scenario, options, folder);
  nlohmann::json summary;
  const NvmFile nvm_file(scenario, folder, summary);
  summary.update(summary_head(scenario, options));
  WaveformTraceFile trace_file(options.trace);
  BranchSite site{inputs, folder, summary, phases};
  LoopEnd loop_end = LoopEnd::end_of_run;
  const std::optional<NodeFailure> failure = run_the_nodes(folder, nvm_file, record, site, loop_end);
  if (loop_end == LoopEnd::branches_done) {
    if (failure) throw *failure;
    return {};  // a forking run after its last branch: its folder only served the branches' copies
  }
  if (options.trace) summary["trace"] = trace_file.finish(!failure);

  google::protobuf::RepeatedPtrField<hil::v1::RadioChunk> last_received;  // still on the uplink at the end
  record.link.finish(record.t_ns, last_received);
  for (const auto& chunk : last_received) record.receiver.on_radio(chunk);
  record.take_radio_fault_reports();
  record.receiver.finish();
  forward_acks(record.receiver, record.downlink);
  record.uart.close();
  if (const auto last = record.uart.last_sequence_sent()) record.receiver.count_missing_at_end(*last);
  record.truth.close();
  record.rig_outputs.close();

  phases.loop_end = Clock::now();
  phases.loop_cpu_s = process_cpu_s() - phases.cpu_start_s;
  const double wall_s = std::chrono::duration<double>(phases.loop_end - phases.start).count();
  if (options.progress) {
    *options.progress << "hil run: analysis started (" << record.receiver.decoded_scans() << " decoded scans)" << std::endl;
  }
  summary["device_time_s"] = static_cast<double>(record.t_ns) * 1e-9;
  summary["wall_time_s"] = wall_s;
  summary["realtime_factor"] = wall_s > 0 ? phases.device_s(record.t_ns) / wall_s : 0.0;
  record.uart.report(record.receiver.counters(), summary);
  record.link.report(record.receiver.counters(), summary);
  // A receiver that accepted other packets than the channel delivered intact is a defect of the run.
  const bool radio_defect = !record.link.receiver_agrees(record.receiver.counters());
  summary["device"] = device_json(record.last_device.counters());
  add_clipping_warnings(scenario.profile, record.last_device.counters(), summary);
  record.receiver.report(summary);
  RunResult result;
  result.radio_accounting_failed = radio_defect;
  // The decoded scans held only for a caller that asks (the reconstruction reads them from disk).
  if (options.keep_decoded) result.decoded = record.receiver.decoded_imu();
  report_pose(scenario, record.receiver, record.truth, record.rig_outputs.vicon_poses(), folder, summary,
              phases, options.plots, options.pose_twin_dir);
  record.rig_outputs.report(summary);
  record.downlink.report(summary);
  record.uart.report_resets(summary);

  // A stop during the analysis marks the run as one during the loop does (its data files are whole).
  const bool interrupted = stop_requested != 0 && !failure;
  const FaultLedger::Reach reach{record.t_ns, record.device_t_ns, record.t_ns, record.t_ns};
  result.unconfirmed_faults = record.faults.report(reach, failure, interrupted, summary);
  if (!result.unconfirmed_faults.empty()) summary["fault_errors"] = result.unconfirmed_faults;
  summary["status"] = failure                                ? "failed"
                      : interrupted                          ? "interrupted"
                      : !result.unconfirmed_faults.empty() ? "fault_not_confirmed"
                      : radio_defect                         ? "radio_accounting_failed"
                                                             : "ok";
  if (failure) {
    summary["error"] = {{"node", failure->node()}, {"t_s", static_cast<double>(failure->t_ns()) * 1e-9},
                        {"what", failure->what()}};
  }
  if (folder.enabled() && options.plots) {
    record.receiver.write_plot(folder.file("channels.svg"), scenario.name + ", seed " + std::to_string(scenario.seed) +
                                                               ": decoded channels against the truth");
  }
  report_phases(phases, record.t_ns, Clock::now(), summary);
  if (options.on_summary) options.on_summary(summary, record.receiver, folder.enabled() ? folder.partial_dir() : std::filesystem::path());

  result.interrupted = interrupted;
  result.summary = summary;
  result.table = format_table(summary);
  if (folder.enabled()) {
    write_file(folder.file("summary.json"), summary.dump(2) + "\n");
    write_file(folder.file("summary.txt"), result.table);
    folder.commit();
  }
  if (failure) throw *failure;
  return result;
}

// A branch's process ends here, never returning into its parent's caller: it reports (the plan's report,
// or `error`) and exits.
[[noreturn]] void end_branch(const RunInputs& in, std::string error) {
  std::string report;
  if (error.empty()) {
    try {
      report = in.plan->branches[*in.branch].report();
    } catch (const std::exception& e) {
      error = std::string("the branch's report failed: ") + e.what();
    }
  }
  const bool sent = error.empty() ? write_branch_record(in.report_fd, 'R', report) : write_branch_record(in.report_fd, 'E', error);
  ::_exit(sent ? 0 : 3);
}

// run_inputs, where a branch's process ends instead of returning.
RunResult run_inputs_to_the_end(RunInputs& inputs) {
  try {
    RunResult result = run_inputs(inputs);
    if (inputs.branch) end_branch(inputs, "");
    return result;
  } catch (const NodeFailure&) {
    if (inputs.branch) end_branch(inputs, "");  // its folder is written: the failure is in it
    throw;
  } catch (const std::exception& e) {
    if (inputs.branch) end_branch(inputs, e.what());
    throw;
  }
}

// A plan that run_branches can keep to the bit (RunBranch's rules); throws std::invalid_argument.
void check_branch_plan(const Scenario& scenario, const RunOptions& options, const BranchPlan& plan) {
  auto refuse = [](const std::string& why) { throw std::invalid_argument("run_branches: " + why); };
  if (options.out_dir.empty()) refuse("the run needs a folder: its branches copy their prefix from it");
  if (options.fork_nodes_at_ns) refuse("a forking run does not also fork its nodes");
  const RoutedFaults own = route_faults(scenario, options.faults);
  if (!own.device.empty() || !own.firmware.empty() || !own.radio.empty() || !own.nodes.empty()) refuse("the run has faults of its own");
  if (!plan.on_branch_end) refuse("no on_branch_end");
  int64_t previous_ns = 0;
  for (size_t i = 0; i < plan.branches.size(); ++i) {
    const RunBranch& b = plan.branches[i];
    const std::string name = "branch " + std::to_string(i);
    const auto latest = branch_point_ns(b.scenario, b.options);
    if (!latest) refuse(name + " cannot branch (branch_point_ns)");
    if (b.t_ns <= 0 || b.t_ns > *latest || b.t_ns % scenario.quantum_ns != 0) {
      refuse(name + " at " + seconds_text(b.t_ns) + ": not a quantum boundary at or before " + seconds_text(*latest));
    }
    if (b.t_ns < previous_ns) refuse(name + " is before the branch ahead of it");
    previous_ns = b.t_ns;
    if (b.scenario.file != scenario.file || b.scenario.name != scenario.name || b.scenario.seed != scenario.seed ||
        b.scenario.duration_s != scenario.duration_s || b.scenario.quantum_ns != scenario.quantum_ns) {
      refuse(name + " is not a branch of this run's scenario (file, name, seed, duration or quantum)");
    }
    if (b.options.transport != options.transport || b.options.node_timeout_s != options.node_timeout_s ||
        b.options.rig_cache_dir != options.rig_cache_dir || b.options.plots != options.plots || b.options.out_dir.empty()) {
      refuse(name + "'s options differ from the run's beyond its folder, faults and twin");
    }
    if (!b.report) refuse(name + " has no report");
  }
}

}  // namespace

RunResult run_scenario(const Scenario& scenario, const RunOptions& options) {
  RunInputs inputs{scenario, options};
  return run_inputs_to_the_end(inputs);
}

std::optional<int64_t> branch_point_ns(const Scenario& scenario, const RunOptions& options) {
  if (options.transport != hil::transport::Kind::ipc || options.trace || !options.node_commands.empty() || options.fork_nodes_at_ns) {
    return std::nullopt;
  }
  const RoutedFaults routed = route_faults(scenario, options.faults);
  if (!routed.radio.empty()) return std::nullopt;
  const auto first = earliest_node_fault(routed);
  if (!first || first->start_ns <= 0) return std::nullopt;
  const int64_t end_ns = static_cast<int64_t>(std::llround(scenario.duration_s * 1e9));
  const int64_t t_ns = (std::min(first->start_ns, end_ns) - 1) / scenario.quantum_ns * scenario.quantum_ns;
  if (t_ns <= 0) return std::nullopt;
  return t_ns;
}

void run_branches(const Scenario& scenario, const RunOptions& options, const BranchPlan& plan) {
  check_branch_plan(scenario, options, plan);
  if (plan.branches.empty()) return;
  RunInputs inputs{scenario, options};
  inputs.plan = &plan;
  run_inputs_to_the_end(inputs);
}

}  // namespace hil::harness
