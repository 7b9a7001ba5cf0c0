// A node killed between two frames, while `hil` is stopped, so that `hil` finds the peer gone in the
// middle of a send or a receive: the run must end with exit code 3 and a message naming the node, its
// signal and its virtual time, within a bounded wall time, on every try (issue 12, defect 1).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../process_table.hpp"
#include "../run_helpers.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using hil::test::read_file;
using hil::test::scratch;

// The pid of the child of `parent` whose command name is `comm`, if there is one.
std::optional<pid_t> child_named(pid_t parent, const std::string& comm) {
  for (const auto& child : hil::test::children_of(parent)) {
    if (child.comm == comm) return child.pid;
  }
  return std::nullopt;
}

// Starts `hil ARGS...` from the source folder with stdout and stderr in `err`.
pid_t start_hil(const std::vector<std::string>& args, const std::filesystem::path& err) {
  std::vector<std::string> all = {std::string(HIL_BIN_DIR) + "/hil"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addchdir_np(&actions, HIL_SOURCE_DIR);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, all[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Waits for `pid` until `deadline`; the exit status, or nullopt if it is still running then.
std::optional<int> wait_until(pid_t pid, Clock::time_point deadline) {
  for (;;) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    if (Clock::now() > deadline) return std::nullopt;
    std::this_thread::sleep_for(5ms);
  }
}

struct Try {
  std::string node, transport;
};

TEST(NodeLoss, NodeKilledWhileHilIsStoppedEndsTheRunNamedAndBounded) {
  // The race needs hil to resume with the peer already gone; about one try in three hit it before the
  // send was bounded. Mostly the device (the reported case), and each node and transport at least once.
  const std::vector<Try> tries = {{"device", "ipc"}, {"device", "tcp"},   {"firmware", "ipc"}, {"device", "ipc"},
                                  {"rig", "tcp"},    {"device", "ipc"},   {"device", "tcp"},   {"firmware", "tcp"},
                                  {"device", "ipc"}, {"rig", "ipc"},      {"device", "tcp"},   {"device", "ipc"}};
  // The runs are long enough (2 device hours) that none can end before its node is killed, at any speed
  // the loop reaches: the kill comes about half a second after the node starts.
  const auto base = scratch("node-loss");
  std::filesystem::create_directories(base);
  int hung = 0;
  for (size_t i = 0; i < tries.size(); ++i) {
    const auto& t = tries[i];
    SCOPED_TRACE("try " + std::to_string(i) + ": kill -9 of " + t.node + " over " + t.transport);
    const auto out = base / ("run-" + std::to_string(i));
    const auto err = base / ("run-" + std::to_string(i) + ".err");
    const pid_t hil = start_hil({"run", "scenarios/static_level.yaml", "--duration", "7200", "--transport", t.transport,
                                 "--node-timeout-s", "2", "--out", out.string(), "--force"},
                                err);
    ASSERT_GT(hil, 0);
    // Let the run start stepping: the node exists, has shaken hands and answered some quanta.
    std::optional<pid_t> node;
    const auto start_deadline = Clock::now() + 20s;
    while (!(node = child_named(hil, "hil-" + t.node)) && Clock::now() < start_deadline) std::this_thread::sleep_for(5ms);
    ASSERT_TRUE(node) << "node " << t.node << " never started";
    std::this_thread::sleep_for(400ms);

    ::kill(hil, SIGSTOP);
    ::kill(*node, SIGKILL);
    std::this_thread::sleep_for(300ms);
    ::kill(hil, SIGCONT);

    // The node's death is seen within a 50-ms slice; the 2-s node timeout is the bound of last resort.
    const auto status = wait_until(hil, Clock::now() + 8s);
    if (!status) {
      ++hung;
      ADD_FAILURE() << "hil still running 8 s after the node was killed; its output:\n" << read_file(err);
      ::kill(hil, SIGKILL);
      ::waitpid(hil, nullptr, 0);
      continue;
    }
    const std::string text = read_file(err);
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 3) << "status " << *status << "\n" << text;
    EXPECT_NE(text.find("node '" + t.node + "' (pid " + std::to_string(*node) + ") was killed by signal 9"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("at virtual time "), std::string::npos) << text;
    EXPECT_EQ(text.find("Interrupted system call"), std::string::npos) << text;
  }
  EXPECT_EQ(hung, 0) << hung << " of " << tries.size() << " tries hung";
  std::filesystem::remove_all(base);
}

}  // namespace
