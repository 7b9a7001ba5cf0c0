// What a `hil` killed with SIGKILL leaves (its ipc scratch folder, its run's .NAME.partial-PID folder)
// is removed by the next run when the owner PID is dead, and never when it is alive (issue 12, defect 11).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "../run_helpers.hpp"

namespace {

using hil::test::hil;
using hil::test::scratch;

// A pid that no process has: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

TEST(Leftovers, StaleScratchAndPartialFoldersOfDeadOwnersAreRemovedLiveOnesKept) {
  const auto base = scratch("leftovers");
  const auto tmp = base / "tmp", runs = base / "runs";
  std::filesystem::create_directories(tmp);
  std::filesystem::create_directories(runs);
  const std::string dead = std::to_string(dead_pid()), alive = std::to_string(::getpid());
  const auto stale_scratch = tmp / ("hil-" + dead + "-Ab12Cd"), live_scratch = tmp / ("hil-" + alive + "-Ef34Gh");
  const auto other = tmp / "hil-notapid-Ij56Kl";
  const auto stale_partial = runs / (".old.partial-" + dead), live_partial = runs / (".busy.partial-" + alive);
  for (const auto& d : {stale_scratch, live_scratch, other, stale_partial, live_partial}) {
    std::filesystem::create_directories(d);
  }
  const auto out = runs / "new";
  const auto r = hil("scenarios/rotation_60deg_1hz.yaml --duration 0.5 --transport ipc --out " + out.string(), out,
                     "TMPDIR=" + tmp.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(stale_scratch));
  EXPECT_FALSE(std::filesystem::exists(stale_partial));
  EXPECT_TRUE(std::filesystem::exists(live_scratch)) << "a live owner's scratch folder was removed";
  EXPECT_TRUE(std::filesystem::exists(live_partial)) << "a live run's partial folder was removed";
  EXPECT_TRUE(std::filesystem::exists(other));
  // The run's own scratch folder is gone with it, and is named after its owner.
  for (const auto& entry : std::filesystem::directory_iterator(tmp)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == live_scratch.filename().string() || name == other.filename().string() ||
                name.rfind("hil-nvm-", 0) == 0)
        << "left behind: " << name;
  }
  std::filesystem::remove_all(base);
}

TEST(Leftovers, ScratchFolderOfAKilledRunIsRemovedByTheNext) {
  const auto base = scratch("leftovers-killed");
  const auto tmp = base / "tmp";
  std::filesystem::create_directories(tmp);
  // A run killed with SIGKILL half-way through: once its scratch folder (named after its pid) and its
  // partial run folder exist, whatever the machine's load (a fixed delay killed it before it made them).
  std::thread killer([&] {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      for (const auto& entry : std::filesystem::directory_iterator(tmp)) {
        const std::string name = entry.path().filename().string();  // hil-<pid>-XXXXXX
        if (name.rfind("hil-", 0) != 0) continue;
        const std::string pid = name.substr(4, name.find('-', 4) - 4);
        if (std::filesystem::exists(base / (".a.partial-" + pid))) {
          ::kill(static_cast<pid_t>(std::stol(pid)), SIGKILL);
          return;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const auto killed = hil("scenarios/rotation_60deg_1hz.yaml --duration 600 --transport ipc --out " + (base / "a").string(),
                          base / "a", "TMPDIR=" + tmp.string() + " timeout -s KILL 120");
  killer.join();
  EXPECT_EQ(killed.exit_code, 128 + 9) << killed.err;
  size_t before = 0;
  for (const auto& entry : std::filesystem::directory_iterator(tmp)) before += entry.path().filename().string().rfind("hil-", 0) == 0;
  EXPECT_EQ(before, 1u) << "the killed run should have left its scratch folder";
  EXPECT_FALSE(std::filesystem::is_empty(base));
  const auto r = hil("scenarios/rotation_60deg_1hz.yaml --duration 0.5 --transport ipc --out " + (base / "b").string(),
                     base / "b", "TMPDIR=" + tmp.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(tmp));
  for (const auto& entry : std::filesystem::directory_iterator(base)) {
    EXPECT_EQ(entry.path().filename().string().find(".partial-"), std::string::npos) << entry.path();
  }
  std::filesystem::remove_all(base);
}

}  // namespace
