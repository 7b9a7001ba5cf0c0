// Node processes cloned by a fork server per program (hil::harness::NodeStarter, docs/protocol.md,
// "Fork servers"): a clone is this process's own child, supervised and reaped like an executed one; a
// program that is no fork server is executed; a fork server that died is replaced by exec.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <thread>

#include "hil/report/child_process.hpp"
#include "../process_table.hpp"

namespace {

using namespace std::chrono_literals;
using hil::harness::NodeStarter;

const std::string kRig = std::string(HIL_BIN_DIR) + "/hil-rig";

// The parent pid of `pid`, or -1 once it is gone.
pid_t parent_of(pid_t pid) {
  const auto e = hil::test::process_entry(pid);
  return e ? e->ppid : -1;
}

// This process's children whose command line holds `word`, but for `except`. (A clone shows its fork
// server's command line: it is a copy of that process.)
std::vector<pid_t> children_with(const std::string& word, const std::vector<pid_t>& except = {}) {
  std::vector<pid_t> found;
  for (const auto& child : hil::test::children_of(::getpid())) {
    if (std::find(except.begin(), except.end(), child.pid) != except.end()) continue;
    if (hil::test::command_line(child.pid).find(word) != std::string::npos) found.push_back(child.pid);
  }
  return found;
}

// A rig node that waits for a harness at an endpoint nobody binds: it lives until it is killed.
std::vector<std::string> waiting_rig() {
  return {kRig, "--connect", "ipc:///nonexistent-hil-node-starter-test", "--name", "rig", "--parent-pid",
          std::to_string(::getpid())};
}

TEST(NodeStarter, ANodeIsClonedAsThisProcesssChildAndReapedHere) {
  NodeStarter starter;
  auto first = starter.start(waiting_rig());
  auto second = starter.start(waiting_rig());
  EXPECT_EQ(starter.cloned(), 2u);
  EXPECT_EQ(starter.executed(), 0u);
  EXPECT_EQ(children_with("--fork-server", {first.pid(), second.pid()}).size(), 1u) << "one fork server for both nodes";
  for (auto* node : {&first, &second}) {
    EXPECT_EQ(parent_of(node->pid()), ::getpid());
    EXPECT_FALSE(node->poll()) << "the node waits for its harness";
    const int status = node->kill_and_reap();
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << hil::harness::describe_exit(status);
  }
}

TEST(NodeStarter, ACloneRunsTheProgramFromItsFirstLine) {
  NodeStarter starter;
  // An unknown option: the program's own argument parser answers, as it would after exec.
  auto node = starter.start({kRig, "--no-such-option"});
  ASSERT_EQ(starter.cloned(), 1u);
  const auto status = node.wait_for(10s);
  ASSERT_TRUE(status);
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) != 0) << hil::harness::describe_exit(*status);
  auto help = starter.start({kRig, "--help"});
  const auto help_status = help.wait_for(10s);
  ASSERT_TRUE(help_status);
  EXPECT_TRUE(WIFEXITED(*help_status) && WEXITSTATUS(*help_status) == 0) << hil::harness::describe_exit(*help_status);
}

TEST(NodeStarter, AProgramThatIsNoForkServerIsExecuted) {
  NodeStarter starter;
  // /bin/true ignores --fork-server and ends without a hello.
  auto node = starter.start({"/bin/true"});
  EXPECT_EQ(starter.cloned(), 0u);
  EXPECT_EQ(starter.executed(), 1u);
  const auto status = node.wait_for(10s);
  ASSERT_TRUE(status);
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0);
}

TEST(NodeStarter, AForkServerKilledFromOutsideIsReplacedByExec) {
  NodeStarter starter;
  starter.start(waiting_rig()).kill_and_reap();
  const auto servers = children_with("--fork-server");
  ASSERT_EQ(servers.size(), 1u);
  ::kill(servers.front(), SIGKILL);
  for (int i = 0; i < 200; ++i) {
    // A zombie until the starter reaps it: wait until the kill has landed.
    const auto e = hil::test::process_entry(servers.front());
    if (!e || e->state == 'Z') break;
    std::this_thread::sleep_for(5ms);
  }
  auto node = starter.start(waiting_rig());
  EXPECT_EQ(starter.cloned(), 1u);
  EXPECT_EQ(starter.executed(), 1u);
  EXPECT_EQ(parent_of(node.pid()), ::getpid());
  node.kill_and_reap();
}

TEST(NodeStarter, ItsForkServersEndWithIt) {
  std::vector<pid_t> servers;
  {
    NodeStarter starter;
    starter.start(waiting_rig()).kill_and_reap();
    servers = children_with("--fork-server");
    ASSERT_EQ(servers.size(), 1u);
  }
  EXPECT_TRUE(children_with("--fork-server").empty());
  EXPECT_NE(::kill(servers.front(), 0), 0) << "the fork server was reaped";
}

}  // namespace
