// The one way the harness starts a child process (the node processes, rsvg-convert): fork and exec
// with limits set in the child, so that no child can hang the harness or exhaust the machine.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::harness {

struct ChildLimits {
  std::chrono::milliseconds wall{0};  // run_tool kills the child after this; 0: the caller supervises it
  uint64_t address_space_bytes = 0;   // RLIMIT_AS of the child; 0: unlimited
  std::string output_file;            // the child's stdout and stderr, created or truncated; empty: inherited
  int control_fd = -1;                // given to the child as its fd 3 (a fork server's socket); -1: none
};

// A child that could not start, or a tool that ended badly (limit exceeded, signal, status != 0).
class ChildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A wait(2) status in words: "exited with status N" or "was killed by signal N (Name)".
std::string describe_exit(int status);

class ChildProcess {
 public:
  // Starts argv[0] (a path) with `argv`, the address-space limit and death with the harness
  // (PR_SET_PDEATHSIG); throws ChildError naming the program when it cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const ChildLimits& limits);
  // Kills (SIGKILL) and reaps a child still running.
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // A child of this process that another one made (a fork server's clone): supervised and reaped here.
  static ChildProcess adopt(pid_t pid);
  // A process that is not this one's child and that its parent reaps only once this one is done with it
  // (a node's clone, docs/protocol.md, "Forking a run"): watched through /proc/PID/stat, whose exit code
  // it keeps while a zombie; killed, never reaped, here.
  static ChildProcess watch_not_a_child(pid_t pid);

  // The child's pid (still valid after it was reaped, for reports).
  pid_t pid() const { return pid_; }
  // The wait status once the child has ended (it is then reaped); nullopt while it runs. Never blocks.
  std::optional<int> poll();
  // Waits at most `timeout` for the child to end; its wait status, or nullopt if it still runs.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  // Kills (SIGKILL) and reaps the child if it still runs, and returns its wait status. Bounded: SIGKILL
  // cannot be caught.
  int kill_and_reap();
  // In a process made by fork(): lets go of a process that belongs to the parent, neither killed nor
  // reaped here (its destructor then does nothing).
  void abandon_after_fork() { pid_ = -1; }

 private:
  ChildProcess() = default;
  // A zombie's or a gone process's wait status, read from /proc (watch_not_a_child); nullopt while it runs.
  std::optional<int> poll_not_a_child();
  pid_t pid_ = -1;
  bool child_ = true;  // false: watch_not_a_child
  std::optional<int> status_;
};

// Starts node processes, from one fork server per program where the program is one
// (hil::transport::serve_forks_if_asked; docs/protocol.md, "Fork servers"), by exec otherwise. A clone
// costs a fraction of an exec and its dynamic linking, which dominate a short node's life (a campaign's
// 4-s trial). Either way the node is a child of this process, supervised as a ChildProcess, and the
// same program from its first line of main: the same bits. One per thread: not thread-safe.
class NodeStarter {
 public:
  NodeStarter();
  ~NodeStarter();
  NodeStarter(const NodeStarter&) = delete;
  NodeStarter& operator=(const NodeStarter&) = delete;
  // argv[0] with `argv`, without limits (a node's answers are bounded by the node timeout). Throws
  // ChildError naming the program when it can be started neither way.
  ChildProcess start(const std::vector<std::string>& argv);
  // Node processes made by a fork server so far, and by exec (a program that is no fork server).
  size_t cloned() const { return cloned_; }
  size_t executed() const { return executed_; }

 private:
  struct Server;
  Server* server_for(const std::string& program);
  std::vector<std::unique_ptr<Server>> servers_;
  size_t cloned_ = 0, executed_ = 0;
};

// Runs a helper tool to completion within `limits` (a wall time is required); throws ChildError naming
// `what` (the tool and the file it works on) when it cannot start, runs out of time (it is then killed)
// or memory, or fails.
void run_tool(const std::vector<std::string>& argv, const ChildLimits& limits, const std::string& what);

// run_tool in two halves, for a caller that runs several tools at once: the constructor starts the tool
// (or throws as run_tool), finished() tells without blocking whether it has ended or run past its wall
// time, and check() waits for the rest of the wall time at most and throws as run_tool would.
class ToolRun {
 public:
  ToolRun(const std::vector<std::string>& argv, const ChildLimits& limits, std::string what);
  bool finished();
  void check();

 private:
  std::string program_, what_;
  ChildLimits limits_;
  std::chrono::steady_clock::time_point deadline_;
  ChildProcess child_;
};

}  // namespace hil::harness
