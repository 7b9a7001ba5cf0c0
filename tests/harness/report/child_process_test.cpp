// The harness's one way of starting a child process: limits set in the child, every wait bounded, and
// a child that exceeds its limits killed and named (issue 12, defect 6).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hil/report/child_process.hpp"
#include "hil/report/plot.hpp"
#include "../run_helpers.hpp"

namespace {

using namespace std::chrono_literals;
using hil::harness::ChildError;
using hil::harness::ChildLimits;
using hil::harness::ChildProcess;
using hil::harness::run_tool;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

TEST(ChildProcess, ToolThatSucceedsReturns) {
  EXPECT_NO_THROW(run_tool({"/bin/true"}, {5s, 0}, "true"));
}

TEST(ChildProcess, ToolPastItsWallTimeIsKilledAndNamed) {
  const auto start = Clock::now();
  try {
    run_tool({"/bin/sleep", "30"}, {300ms, 0}, "sleep waiting on file.svg");
    FAIL() << "a tool past its wall time must be reported";
  } catch (const ChildError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sleep waiting on file.svg"), std::string::npos) << what;
    EXPECT_NE(what.find("wall-time limit of 0.3 s"), std::string::npos) << what;
  }
  EXPECT_LT(seconds_since(start), 3.0);
}

TEST(ChildProcess, ToolPastItsMemoryLimitFailsAndIsNamed) {
  // The shell holds 256 MB in a variable: beyond a 64-MiB address space, its allocation fails.
  const auto start = Clock::now();
  try {
    run_tool({"/bin/sh", "-c", "x=$(head -c 268435456 /dev/zero | tr '\\0' a); echo ${#x}"}, {20s, 64ull << 20},
             "sh holding 256 MB");
    FAIL() << "a tool past its memory limit must fail";
  } catch (const ChildError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sh holding 256 MB"), std::string::npos) << what;
    EXPECT_NE(what.find("64 MiB address space"), std::string::npos) << what;
  }
  EXPECT_LT(seconds_since(start), 15.0);
}

TEST(ChildProcess, ProgramThatCannotStartIsNamed) {
  try {
    ChildProcess child({"/nonexistent/tool"}, {});
    FAIL() << "a missing program must be reported";
  } catch (const ChildError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start /nonexistent/tool"), std::string::npos) << e.what();
  }
}

TEST(ChildProcess, RunningChildIsKilledAndReapedOnDestruction) {
  pid_t pid = -1;
  {
    ChildProcess child({"/bin/sleep", "30"}, {});
    pid = child.pid();
    EXPECT_FALSE(child.poll());
    EXPECT_FALSE(child.wait_for(50ms));
  }
  // Reaped: no zombie, no process left with that pid as our child.
  EXPECT_EQ(::waitpid(pid, nullptr, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}

TEST(ChildProcess, ExitStatusAndSignalAreDescribed) {
  ChildProcess exited({"/bin/sh", "-c", "exit 7"}, {});
  const auto status = exited.wait_for(5s);
  ASSERT_TRUE(status);
  EXPECT_EQ(hil::harness::describe_exit(*status), "exited with status 7");
  ChildProcess killed({"/bin/sleep", "30"}, {});
  EXPECT_EQ(hil::harness::describe_exit(killed.kill_and_reap()), "was killed by signal 9 (Killed)");
}

TEST(SvgToPng, AFailedConversionIsAWarningNamingToolAndFile) {
  const auto warning = hil::harness::svg_to_png_or_warning("/bin/false", "/nowhere/plot.svg", "/nowhere/plot.png");
  ASSERT_TRUE(warning);
  EXPECT_NE(warning->find("false converting plot.svg to PNG: /bin/false exited with status 1"), std::string::npos) << *warning;
}

TEST(SvgToPng, PathologicalPlotEndsInBoundedTimeAndAFailureIsAWarning) {
  const auto tool = hil::harness::find_on_path("rsvg-convert");
  if (!tool) GTEST_SKIP() << "rsvg-convert (librsvg2-bin) missing";
  const auto dir = std::filesystem::temp_directory_path() / ("hil-child-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // A one-megabyte title, as a one-megabyte scenario name makes: minutes at gigabytes unbounded.
  {
    std::ofstream svg(dir / "huge.svg");
    svg << "<svg xmlns='http://www.w3.org/2000/svg' width='800' height='200'><text x='10' y='20'>"
        << std::string(1 << 20, 'a') << "</text></svg>\n";
  }
  // Within its address-space limit rsvg-convert either copes in seconds or fails: never minutes.
  const auto start = Clock::now();
  const auto warning = hil::harness::svg_to_png_or_warning(*tool, dir / "huge.svg", dir / "huge.png");
  EXPECT_LT(seconds_since(start), 65.0);
  if (warning) {
    EXPECT_NE(warning->find("rsvg-convert converting huge.svg to PNG"), std::string::npos) << *warning;
    EXPECT_FALSE(std::filesystem::exists(dir / "huge.png"));
  } else {
    EXPECT_TRUE(std::filesystem::exists(dir / "huge.png"));
  }
  std::filesystem::remove_all(dir);
}

TEST(SvgToPng, SeveralAtOnceMakeEachPngWholeAndNameTheOneThatFailed) {
  if (!hil::harness::find_on_path("rsvg-convert")) GTEST_SKIP() << "rsvg-convert (librsvg2-bin) missing";
  const auto dir = std::filesystem::temp_directory_path() / ("hil-pngs-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> svgs;
  for (int i = 0; i < 5; ++i) {
    svgs.push_back(dir / ("plot" + std::to_string(i) + ".svg"));
    std::ofstream(svgs.back()) << "<svg xmlns='http://www.w3.org/2000/svg' width='80' height='20'><text x='1' y='15'>"
                               << i << "</text></svg>\n";
  }
  std::ofstream(dir / "plot3.svg") << "not an svg\n";  // the fourth fails
  const auto warnings = hil::harness::pngs_beside(svgs, 2);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("rsvg-convert converting plot3.svg to PNG"), std::string::npos) << warnings[0];
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(std::filesystem::exists(dir / ("plot" + std::to_string(i) + ".png")), i != 3) << i;
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path() << " left behind";
  }
  // The same PNG as one conversion alone makes.
  ASSERT_FALSE(hil::harness::svg_to_png_or_warning(*hil::harness::find_on_path("rsvg-convert"), svgs[0], dir / "alone.png"));
  EXPECT_EQ(hil::test::read_file(dir / "alone.png"), hil::test::read_file(dir / "plot0.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
