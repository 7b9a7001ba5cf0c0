// The one way the harness starts a child process (the node processes, rsvg-convert): fork and exec
// with limits set in the child, so that no child can hang the harness or exhaust the machine.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hil::harness {

struct ChildLimits {
  std::chrono::milliseconds wall{0};  // run_tool kills the child after this; 0: the caller supervises it
  uint64_t address_space_bytes = 0;   // RLIMIT_AS of the child; 0: unlimited
  std::string output_file;            // the child's stdout and stderr, created or truncated; empty: inherited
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

  // The child's pid (still valid after it was reaped, for reports).
  pid_t pid() const { return pid_; }
  // The wait status once the child has ended (it is then reaped); nullopt while it runs. Never blocks.
  std::optional<int> poll();
  // Waits at most `timeout` for the child to end; its wait status, or nullopt if it still runs.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  // Kills (SIGKILL) and reaps the child if it still runs, and returns its wait status. Bounded: SIGKILL
  // cannot be caught.
  int kill_and_reap();

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// Runs a helper tool to completion within `limits` (a wall time is required); throws ChildError naming
// `what` (the tool and the file it works on) when it cannot start, runs out of time (it is then killed)
// or memory, or fails.
void run_tool(const std::vector<std::string>& argv, const ChildLimits& limits, const std::string& what);

}  // namespace hil::harness
