#include "hil/transport/node.hpp"

#include <CLI/CLI.hpp>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <malloc.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace hil::transport {

using namespace std::chrono_literals;

void FaultPlan::load(const google::protobuf::RepeatedPtrField<hil::v1::NodeFault>& faults) {
  faults_.assign(faults.begin(), faults.end());
}

bool FaultPlan::due(int64_t step_end_ns) {
  for (const auto& fault : faults_) {
    if (step_end_ns < fault.at_t_ns()) continue;
    if (fault.kind() == hil::v1::NodeFault::KIND_CRASH) std::abort();
    if (fault.kind() == hil::v1::NodeFault::KIND_HANG) return true;
  }
  return false;
}

void handshake(Link& link, const NodeIdentity& identity, std::chrono::milliseconds timeout) {
  hil::v1::Frame hello;
  auto* h = hello.mutable_hello();
  h->set_protocol_version(hil::v1::PROTOCOL_VERSION_CURRENT);
  h->set_kind(identity.kind);
  h->set_node_name(identity.name);
  h->set_pid(static_cast<uint32_t>(::getpid()));
  link.send(hello);
  auto reply = link.receive(timeout);
  if (!reply) throw TransportError("no HelloAck from the harness on " + link.endpoint());
  if (!reply->has_hello_ack()) throw TransportError("expected HelloAck from the harness");
  if (!reply->hello_ack().accepted()) {
    throw TransportError("the harness refused node '" + identity.name + "': " + reply->hello_ack().reason());
  }
  if (reply->hello_ack().protocol_version() != hil::v1::PROTOCOL_VERSION_CURRENT) {
    throw TransportError("the harness speaks protocol version " + std::to_string(reply->hello_ack().protocol_version()) +
                         ", node '" + identity.name + "' version " + std::to_string(hil::v1::PROTOCOL_VERSION_CURRENT));
  }
}

hil::v1::Frame error_frame(const std::string& node_name, int32_t code, const std::string& what, int64_t t_ns) {
  hil::v1::Frame frame;
  auto* e = frame.mutable_error();
  e->set_node_name(node_name);
  e->set_code(code);
  e->set_what(what);
  e->set_t_ns(t_ns);
  return frame;
}

namespace {

int64_t end_time_of(const hil::v1::Frame& frame) {
  switch (frame.body_case()) {
    case hil::v1::Frame::kRigStep: return frame.rig_step().t_end_ns();
    case hil::v1::Frame::kDeviceStep: return frame.device_step().t_end_ns();
    case hil::v1::Frame::kFirmwareStep: return frame.firmware_step().t_end_ns();
    case hil::v1::Frame::kDrain: return frame.drain().t_ns();
    default: return 0;
  }
}

// The harness named by --parent-pid (0: none, an in-process node, ended by the context's shutdown), or
// in a clone the Fork's harness.
int harness_pid = 0;
bool is_clone = false;
// Clones this process made; the ended ones are reaped at the next frame, by when their harness has
// read their exit status (docs/protocol.md, "Forking a run").
size_t clones_made = 0;

void reap_ended_clones() {
  while (::waitpid(-1, nullptr, WNOHANG) > 0) {
  }
}

}  // namespace

hil::v1::Frame NodeHandler::forked(const hil::v1::Fork&, Context&) {
  throw std::runtime_error("this node cannot fork");
}

bool fork_node(const hil::v1::Fork& fork, int64_t t_ns, Context& context, Link& link, const NodeIdentity& identity) {
  std::cout.flush();
  std::fflush(nullptr);
  // glibc's fork, not a raw clone: it takes malloc's locks around the fork, and ZeroMQ's threads exist.
  const pid_t pid = ::fork();
  if (pid < 0) throw TransportError("node '" + identity.name + "' cannot fork: " + std::strerror(errno));
  if (pid > 0) {
    ++clones_made;
    hil::v1::Frame forked;
    forked.mutable_forked()->set_clone_pid(static_cast<uint32_t>(pid));
    forked.mutable_forked()->set_t_ns(t_ns);
    link.send(forked);
    return false;
  }
  // The clone: only this thread was copied. The parent's context and link stay as they are, unused.
  is_clone = true;
  clones_made = 0;
  harness_pid = static_cast<int>(fork.harness_pid());
  link.abandon_after_fork();
  context.renew_after_fork();
  link = Link::connect(context, fork.harness_endpoint());
  handshake(link, identity, 30s);
  return true;
}

hil::v1::Frame await_frame(Link& link) {
  for (;;) {
    if (auto frame = link.receive(1000ms)) {
      if (clones_made > 0) reap_ended_clones();
      return std::move(*frame);
    }
    if (harness_gone()) {
      throw TransportError("the harness (pid " + std::to_string(harness_pid) + ") is gone; no frame will come on " +
                           link.endpoint());
    }
  }
}

int serve(Link& link, const NodeIdentity& identity, NodeHandler& handler, Context* forkable) {
  try {
    try {
      handshake(link, identity, 30s);
    } catch (const TransportError& e) {
      std::cerr << identity.name << ": " << e.what() << "\n";  // refused, or no harness answered
      return 1;
    }
    FaultPlan faults;
    bool hung = false;
    for (;;) {
      hil::v1::Frame frame = await_frame(link);
      if (hung) continue;  // an injected hang: keep the link open, answer nothing
      if (frame.has_stop()) {
        hil::v1::Frame stopped;
        stopped.mutable_stopped()->set_t_ns(handler.time_ns());
        link.send(stopped);
        return 0;
      }
      try {
        if (frame.has_configure()) {
          faults.load(frame.configure().faults());
          link.send(handler.configure(frame.configure()));
          continue;
        }
        if (frame.has_fork()) {
          if (forkable == nullptr) throw std::runtime_error("an in-process node cannot fork");
          if (fork_node(frame.fork(), handler.time_ns(), *forkable, link, identity)) {
            faults.load(frame.fork().faults());
            link.send(handler.forked(frame.fork(), *forkable));
          }
          continue;
        }
        if (faults.due(end_time_of(frame))) {
          hung = true;
          continue;
        }
        link.send(handler.step(frame));
      } catch (const TransportError&) {
        throw;
      } catch (const std::exception& e) {
        link.send(error_frame(identity.name, -1, e.what(), handler.time_ns()));
        return 1;
      }
    }
  } catch (const TransportError& e) {
    // The harness stopped the run (context shut down) or went away: nothing left to answer.
    if (harness_gone()) std::cerr << identity.name << ": " << e.what() << "\n";
    return 1;
  }
}

NodeArgs parse_node_args(int argc, char** argv, const std::string& default_name) {
  NodeArgs args;
  args.name = default_name;
  CLI::App app{"hil node '" + default_name + "': started by `hil run`, not by hand"};
  app.add_option("--connect", args.connect, "endpoint of the harness (ipc://... or tcp://...)")->required();
  app.add_option("--name", args.name, "node name used in reports");
  app.add_option("--parent-pid", args.parent_pid, "exit when this process (the harness) ends");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e) == 0 ? 0 : 2);
  }
  return args;
}

void exit_with_parent(int parent_pid) {
  if (parent_pid <= 0) return;
  harness_pid = parent_pid;
  // A Ctrl-C reaches the whole process group: the harness decides how the run ends, not the nodes.
  std::signal(SIGINT, SIG_IGN);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent_pid) std::exit(1);  // the harness already went away before prctl
}

// PR_SET_PDEATHSIG covers the usual case; this covers a harness whose death it missed (the signal goes
// with the parent's thread, not its process).
bool harness_gone() {
  if (harness_pid <= 0) return false;
  return is_clone ? process_is_gone(harness_pid) : ::getppid() != harness_pid;
}

void keep_large_buffers_on_heap() {
  ::mallopt(M_MMAP_THRESHOLD, 64 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 128 << 20);
}

}  // namespace hil::transport
