// A lockstep link between the harness and one node, carrying hil.v1.Frame messages over ZeroMQ.
// The harness listens (one link per node); a node connects. ZeroMQ is an implementation detail.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hil/v1/frames.pb.h"

namespace hil::transport {

enum class Kind { inproc, ipc, tcp };

// "inproc" | "ipc" | "tcp"; throws std::invalid_argument naming the accepted values.
Kind parse_kind(std::string_view text);
std::string_view to_string(Kind kind);

// A broken link (not a timeout: "no message yet" is not an error).
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Owns the ZeroMQ context. inproc links must share one Context; process nodes each make their own.
class Context {
 public:
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  // Makes every blocking receive on links of this context fail with TransportError (used to stop
  // in-process nodes when a run is aborted).
  void shutdown();
  void* native();
  // In a process made by fork() while this context was alive (a node's clone, docs/protocol.md,
  // "Forking a run"): lets go of the parent's context without terminating it (its threads were not
  // copied, and terminating it would signal the parent's) and makes a fresh one in its place.
  void renew_after_fork();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A private folder for ipc endpoints, removed with its sockets when destroyed, so parallel runs never collide.
// Named hil-PID-XXXXXX after its owner, so that a later run can tell a leftover of a killed one.
class ScratchDir {
 public:
  // Removes the leftovers of dead owners (remove_stale_scratch_dirs), then makes a fresh folder.
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // In a process made by fork(): the folder stays the parent's, which removes it; this one only makes
  // endpoints in it.
  void abandon_after_fork() { owned_ = false; }

 private:
  std::filesystem::path path_;
  bool owned_ = true;
};

// Removes the scratch folders in `parent` whose owner (the PID in the name) is dead, and returns how many;
// never one whose owner is alive or unknown. A folder is left behind only by a killed owner.
size_t remove_stale_scratch_dirs(const std::filesystem::path& parent);

// True when no process has this pid (kill(pid, 0) fails with ESRCH) or it is a zombie: the owner of a
// leftover is dead.
bool process_is_gone(long pid);

// The fields of /proc/PID/stat after the command name: [0] is field 3 (the state: R, S, Z, ...), [k] is
// field k + 3 (proc(5)); nullopt when no process has this pid.
std::optional<std::vector<std::string>> process_stat_fields(long pid);

// A fresh endpoint for `name` that no other run uses: inproc a name unique in this process, ipc a socket
// file in `scratch`, tcp 127.0.0.1 with the port left to the system at bind time.
std::string fresh_endpoint(Kind kind, const std::string& name, const ScratchDir* scratch);

class Link {
 public:
  // Harness side: binds a fresh endpoint for node `name`. tcp binds 127.0.0.1 on a port chosen by the
  // system; ipc binds a socket file in `scratch`; inproc a name unique in this process.
  static Link listen(Context& context, Kind kind, const std::string& name, const ScratchDir* scratch);
  // Binds a given endpoint ("tcp://127.0.0.1:*" takes a free port; endpoint() tells which).
  static Link bind(Context& context, const std::string& endpoint);
  // Node side.
  static Link connect(Context& context, const std::string& endpoint);

  Link(Link&&) noexcept;
  Link& operator=(Link&&) noexcept;
  ~Link();

  const std::string& endpoint() const;
  // In a process made by fork(): lets go of the parent's socket without closing it (closing would write
  // into the parent's context). Nothing but assignment may follow.
  void abandon_after_fork();
  // Sends within `timeout`: false when no peer took the frame in time (the peer is gone, or not yet
  // connected); a signal during the wait is retried within the timeout. Throws TransportError when the
  // link is broken or the context was shut down.
  bool send(const hil::v1::Frame& frame, std::chrono::milliseconds timeout);
  // send(frame, kSendTimeout); throws TransportError naming the endpoint when the frame could not leave.
  void send(const hil::v1::Frame& frame);
  // Waits at most `timeout` for a frame (a signal during the wait is retried within it). nullopt when
  // none came; throws TransportError when the link is broken or the context was shut down, and when a
  // frame cannot be parsed.
  std::optional<hil::v1::Frame> receive(std::chrono::milliseconds timeout);

  // The bound of send(frame): a peer that takes no frame for this long is gone.
  static constexpr std::chrono::milliseconds kSendTimeout{10000};

  uint64_t frames_sent() const;
  uint64_t frames_received() const;
  uint64_t bytes_sent() const;
  uint64_t bytes_received() const;

 private:
  struct Impl;
  explicit Link(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hil::transport
