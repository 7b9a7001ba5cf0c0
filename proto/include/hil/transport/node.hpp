// The node side of the lockstep protocol (docs/protocol.md): handshake, configuration, steps, stop.
// motion-rig-sim and virtual-device serve through serve(); the firmware's host HAL uses the pieces.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "hil/transport/link.hpp"

namespace hil::transport {

struct NodeIdentity {
  hil::v1::NodeKind kind = hil::v1::NODE_KIND_UNSPECIFIED;
  std::string name;
};

// What a node does between Configure and Stop.
class NodeHandler {
 public:
  virtual ~NodeHandler() = default;
  // Returns the Ready frame (or throws std::exception: reported to the harness as an Error frame).
  virtual hil::v1::Frame configure(const hil::v1::Configure& configure) = 0;
  // Answers one step frame (RigStep, DeviceStep, Drain).
  virtual hil::v1::Frame step(const hil::v1::Frame& frame) = 0;
  // Virtual time the node has reached, for error reports.
  virtual int64_t time_ns() const = 0;
  // In a clone made by a Fork frame, once the new harness accepted it: takes the Fork's endpoints, files
  // and faults (`context` is the clone's own) and returns the Ready frame the clone sends first. Throws
  // std::exception when it cannot (the default: the node does not fork).
  virtual hil::v1::Frame forked(const hil::v1::Fork& fork, Context& context);
};

// Faults a node applies to itself (hil.v1.NodeFault), checked at the end time of each step.
class FaultPlan {
 public:
  void load(const google::protobuf::RepeatedPtrField<hil::v1::NodeFault>& faults);
  // Aborts the process for a due crash fault; returns true when a hang fault is due (stop answering).
  bool due(int64_t step_end_ns);

 private:
  std::vector<hil::v1::NodeFault> faults_;
};

// Sends Hello and waits for HelloAck; throws TransportError when refused or when nothing comes in time.
void handshake(Link& link, const NodeIdentity& identity, std::chrono::milliseconds timeout);

// Makes an Error frame that names the node and the virtual time.
hil::v1::Frame error_frame(const std::string& node_name, int32_t code, const std::string& what, int64_t t_ns);

// Waits for the next frame on `link` for as long as the harness lives; throws TransportError once the
// harness is gone (checked every second), so that a node never outlives its run by more than that.
hil::v1::Frame await_frame(Link& link);

// Runs a node until Stop: handshake, Configure, steps, and Fork frames when `forkable` (the context of
// `link`) is given: a process node's. Returns the exit code (0 after Stop), in a clone too.
int serve(Link& link, const NodeIdentity& identity, NodeHandler& handler, Context* forkable = nullptr);

// The node's side of a Fork frame (docs/protocol.md, "Forking a run"), at virtual time `t_ns`. In the
// parent: answers Forked on `link` and returns false. In the clone: renews `context`, puts a link to
// the Fork's harness endpoint in place of `link` (the parent's is let go, never closed), ends with the
// Fork's harness from now on, says Hello and returns true once accepted. Throws TransportError when the
// fork fails or the new harness refuses the clone.
bool fork_node(const hil::v1::Fork& fork, int64_t t_ns, Context& context, Link& link, const NodeIdentity& identity);

// Command line of a node process: --connect ENDPOINT [--name NAME] [--parent-pid PID].
struct NodeArgs {
  std::string connect;
  std::string name;
  int parent_pid = 0;
};
// Parses the node command line; prints a usage error and exits with 2 on bad input.
NodeArgs parse_node_args(int argc, char** argv, const std::string& default_name);
// The node process ends with the harness: a node never outlives the run that started it.
void exit_with_parent(int parent_pid);
// True when the harness this process ends with has ended: exit_with_parent's (this process was
// re-parented), or in a clone the Fork's (checked by its pid: it is not the clone's parent).
bool harness_gone();

// Frames of a quantum are large (hundreds of kB) and made anew each quantum. Keeps them on the heap
// instead of fresh mmap'ed pages, whose page faults otherwise cost more than the copies.
void keep_large_buffers_on_heap();

}  // namespace hil::transport
