// Long runs as a user starts them: past the device clock's 2^32 µs wrap (71.6 min) with every output,
// and SIGTERM during the analysis that follows the loop.
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "../run_helpers.hpp"

extern char** environ;

namespace {

using hil::test::read_file;
using hil::test::scratch;
using hil::test::summary;

constexpr double kWrapS = 4294.967296;
constexpr double kPeakRssBoundMb = 200;  // measured 160 MB (docs/performance.md, "Long runs: the streams not held")

// Every row of a CSV file ends in a newline and has the header's number of fields.
void expect_whole_csv(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  ASSERT_FALSE(text.empty()) << file;
  EXPECT_EQ(text.back(), '\n') << file << " ends inside a row";
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  size_t row = 1;
  while (std::getline(lines, line)) {
    ++row;
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), fields) << file << " row " << row;
  }
}

// In the suite, not under the sanitizers (.ci/run): about a minute of closed loop.
TEST(LongRun, StaticRunPastTheClockWrapEndsWithEveryOutput) {
  const auto dir = scratch("past-the-wrap");
  const auto r = hil::test::hil("scenarios/static_level.yaml --duration 4400 --transport inproc --quiet --out " +
                                    dir.string(),
                                dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["radio"]["accounted"], true);
  ASSERT_TRUE(s["pose"].contains("samples")) << s["pose"].dump();
  EXPECT_GT(s["pose"]["t_last_s"].get<double>(), kWrapS + 100);
  EXPECT_GT(s["pose"]["samples"].get<double>(), 4400 * 199.0);
  for (const char* csv : {"samples.csv", "truth.csv", "pose.csv"}) expect_whole_csv(dir / csv);
  EXPECT_EQ(hil::test::line_count(dir / "pose.csv"), s["pose"]["samples"].get<size_t>() + 1);
  EXPECT_TRUE(std::filesystem::exists(dir / "pose.svg"));
  // Peak memory is deterministic enough for a bound (time is not): the largest resident set of the
  // children this test process waited for, i.e. of `hil run` (the shell that started it is smaller).
  rusage children{};
  ASSERT_EQ(::getrusage(RUSAGE_CHILDREN, &children), 0);
  const double peak_rss_mb = static_cast<double>(children.ru_maxrss) / 1024.0;  // ru_maxrss is in kB
  std::cout << "4400-s run: whole run " << r.wall_s << " s wall, loop " << s["wall_time_s"] << " s, peak RSS "
            << peak_rss_mb << " MB, phases " << s["phases"].dump() << "\n";
  // Streamed: the truth, the trajectory and the comparison are not held; the decoded record held once
  // by the reconstruction's interpolants (docs/performance.md, "Memory"). It was 1.5 GB when all was held.
  EXPECT_LT(peak_rss_mb, kPeakRssBoundMb);
  if (!HasFailure()) std::filesystem::remove_all(dir);  // about 650 MB of data files
}

// A child `hil run` whose stderr the test reads line by line.
class RunningHil {
 public:
  explicit RunningHil(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addchdir_np(&actions, HIL_SOURCE_DIR);  // scenario paths as a user gives them
    const std::string exe = std::string(HIL_BIN_DIR) + "/hil";
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, exe.c_str(), &actions, nullptr, argv.data(), environ) != 0) throw std::runtime_error("spawn");
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    err_ = fds[0];
  }
  ~RunningHil() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (err_ >= 0) ::close(err_);
  }
  // Reads stderr until `text` appears (true) or the stream ends or `timeout` passes (false).
  bool wait_for(const std::string& text, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{err_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buffer[4096];
      const ssize_t n = ::read(err_, buffer, sizeof buffer);
      if (n <= 0) return false;
      stderr_.append(buffer, static_cast<size_t>(n));
      if (stderr_.find(text) != std::string::npos) return true;
    }
    return false;
  }
  // The exit code (128 + signal for a signal) once it ends, or -1 if it has not within `timeout`.
  int wait_exit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() > deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  pid_t pid() const { return pid_; }
  const std::string& err() const { return stderr_; }

 private:
  pid_t pid_ = -1;
  int err_ = -1;
  std::string stderr_;
};

// The analysis of a 300-s run takes seconds; SIGTERM as soon as it starts (its progress line on stderr)
// ends the run at once, marked interrupted, with the data files whole.
TEST(Interrupt, SigtermDuringTheAnalysisEndsTheRunAtOnce) {
  const auto dir = scratch("interrupt-analysis");
  RunningHil run({"run", "scenarios/rotation_60deg_1hz.yaml", "--duration", "300", "--transport", "inproc", "--out",
                  dir.string()});
  ASSERT_TRUE(run.wait_for("hil run: analysis started", std::chrono::seconds(240))) << run.err();
  const auto signalled = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(run.pid(), SIGTERM), 0);
  const int code = run.wait_exit(std::chrono::seconds(20));
  const double latency_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  ASSERT_EQ(code, 130) << run.err();
  std::cout << "SIGTERM to exit: " << latency_s << " s\n";
  // The goal is within 1 s; the bound leaves room for a loaded machine, and the analysis alone takes longer.
  EXPECT_LT(latency_s, 3.0);
  const auto s = summary(dir);
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_DOUBLE_EQ(s["device_time_s"].get<double>(), 300.0);
  EXPECT_NE(s["pose"].dump().find("interrupted"), std::string::npos) << s["pose"].dump();
  EXPECT_EQ(s["radio"]["accounted"], true);
  for (const char* csv : {"samples.csv", "truth.csv"}) expect_whole_csv(dir / csv);
  EXPECT_FALSE(std::filesystem::exists(dir / "pose.csv") && !read_file(dir / "pose.csv").ends_with("\n"));
  EXPECT_EQ(hil::test::sha256_of(dir / "radio.bin"), s["radio"]["radio_bin_sha256"]);
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
