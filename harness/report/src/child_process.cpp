#include "hil/report/child_process.hpp"
#include "hil/transport/link.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>

extern char** environ;

namespace hil::harness {

using Clock = std::chrono::steady_clock;

std::string describe_exit(int status) {
  if (WIFSIGNALED(status)) {
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  }
  return "exited with status " + std::to_string(WEXITSTATUS(status));
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const ChildLimits& limits) {
  if (argv.empty()) throw ChildError("cannot start a child process: no program given");
  // Everything the child needs is made before fork: between fork and exec a multithreaded parent's
  // child may only make async-signal-safe calls.
  std::vector<std::string> args = argv;
  std::vector<char*> c_argv;
  for (auto& a : args) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  int output = -1;  // opened before fork, like everything else the child uses
  if (!limits.output_file.empty()) {
    output = ::open(limits.output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (output < 0) throw ChildError("cannot start " + argv[0] + ": cannot write " + limits.output_file + ": " + std::strerror(errno));
  }
  int report[2];  // the child writes errno here when exec fails; closed by a successful exec
  if (::pipe2(report, O_CLOEXEC) != 0) {
    const int e = errno;
    if (output >= 0) ::close(output);
    throw ChildError("cannot start " + argv[0] + ": pipe: " + std::strerror(e));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(report[0]);
    ::close(report[1]);
    if (output >= 0) ::close(output);
    throw ChildError("cannot start " + argv[0] + ": fork: " + std::strerror(e));
  }
  if (pid == 0) {
    ::close(report[0]);
    if (output >= 0 && (::dup2(output, STDOUT_FILENO) < 0 || ::dup2(output, STDERR_FILENO) < 0)) ::_exit(127);
    // dup2 onto itself would keep the descriptor's close-on-exec flag: clear it instead.
    if (limits.control_fd >= 0 && (limits.control_fd == 3 ? ::fcntl(3, F_SETFD, 0) : ::dup2(limits.control_fd, 3)) < 0) ::_exit(127);
    if (limits.address_space_bytes > 0) {
      const rlimit limit{limits.address_space_bytes, limits.address_space_bytes};
      ::setrlimit(RLIMIT_AS, &limit);
    }
    // A child never outlives the harness, even one killed with SIGKILL.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::execve(c_argv[0], c_argv.data(), environ);
    const int e = errno;
    [[maybe_unused]] const ssize_t n = ::write(report[1], &e, sizeof e);
    ::_exit(127);
  }
  ::close(report[1]);
  if (output >= 0) ::close(output);
  pid_ = pid;
  int child_errno = 0;
  ssize_t n = 0;
  do {
    n = ::read(report[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    kill_and_reap();
    throw ChildError("cannot start " + argv[0] + ": " + std::strerror(child_errno));
  }
}

ChildProcess ChildProcess::adopt(pid_t pid) {
  ChildProcess child;
  child.pid_ = pid;
  return child;
}

ChildProcess ChildProcess::watch_not_a_child(pid_t pid) {
  ChildProcess process;
  process.pid_ = pid;
  process.child_ = false;
  return process;
}

std::optional<int> ChildProcess::poll_not_a_child() {
  const auto fields = hil::transport::process_stat_fields(pid_);
  // Gone: already reaped by its parent, which reaps only after the run let it go, so its status is lost.
  if (!fields || fields->empty()) return status_ = W_EXITCODE(255, 0);
  if ((*fields)[0] != "Z" && (*fields)[0] != "X") return std::nullopt;
  // Field 52, exit_code: the wait status (proc(5), Linux 3.5 and later).
  int status = W_EXITCODE(255, 0);
  if (fields->size() > 49) {
    try {
      status = std::stoi((*fields)[49]);
    } catch (const std::exception&) {
    }
  }
  return status_ = status;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0) kill_and_reap();
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_), child_(other.child_), status_(other.status_) {
  other.pid_ = -1;
}

std::optional<int> ChildProcess::poll() {
  if (status_ || pid_ <= 0) return status_;
  if (!child_) return poll_not_a_child();
  int status = 0;
  pid_t r;
  do {
    r = ::waitpid(pid_, &status, WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == pid_) status_ = status;
  return status_;
}

std::optional<int> ChildProcess::wait_for(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  // Short sleeps first: most children asked to end do so within a few milliseconds.
  auto nap = std::chrono::milliseconds(1);
  for (;;) {
    if (auto status = poll()) return status;
    const auto now = Clock::now();
    if (now >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::min<Clock::duration>(nap, deadline - now));
    nap = std::min(nap * 2, std::chrono::milliseconds(20));
  }
}

int ChildProcess::kill_and_reap() {
  if (pid_ <= 0) return status_.value_or(0);
  if (poll()) return *status_;
  ::kill(pid_, SIGKILL);
  if (!child_) {
    // Its parent reaps it; it has ended once a zombie (SIGKILL cannot be caught).
    if (!wait_for(std::chrono::seconds(5))) status_ = W_EXITCODE(255, 0);
    return *status_;
  }
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  status_ = status;
  return *status_;
}

namespace {
std::string seconds(std::chrono::milliseconds t) {
  std::string text = std::to_string(static_cast<double>(t.count()) / 1000.0);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return text + " s";
}

std::string limits_text(const ChildLimits& limits) {
  std::string text = "limits: " + seconds(limits.wall) + " wall";
  if (limits.address_space_bytes > 0) text += ", " + std::to_string(limits.address_space_bytes >> 20) + " MiB address space";
  return text;
}
}  // namespace

ToolRun::ToolRun(const std::vector<std::string>& argv, const ChildLimits& limits, std::string what)
    : program_(argv.empty() ? std::string() : argv[0]),
      what_(std::move(what)),
      limits_(limits),
      deadline_(Clock::now() + limits.wall),
      child_(limits.wall.count() > 0 ? ChildProcess(argv, limits)
                                     : throw ChildError(what_ + ": a helper tool needs a wall-time limit")) {}

bool ToolRun::finished() { return child_.poll().has_value() || Clock::now() >= deadline_; }

void ToolRun::check() {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now());
  const auto status = child_.wait_for(std::max(left, std::chrono::milliseconds(0)));
  if (!status) {
    child_.kill_and_reap();
    throw ChildError(what_ + ": " + program_ + " was killed after its wall-time limit of " + seconds(limits_.wall) +
                     " (" + limits_text(limits_) + ")");
  }
  if (!WIFEXITED(*status) || WEXITSTATUS(*status) != 0) {
    throw ChildError(what_ + ": " + program_ + " " + describe_exit(*status) + " (" + limits_text(limits_) + ")");
  }
}

void run_tool(const std::vector<std::string>& argv, const ChildLimits& limits, const std::string& what) {
  ToolRun(argv, limits, what).check();
}

}  // namespace hil::harness
