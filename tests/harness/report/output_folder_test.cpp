// A run's folder (hil/report/output_folder.hpp): staged beside its final name and renamed into place, and
// moved in a forked process onto a copy, every open writer following it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "hil/report/output_folder.hpp"

namespace {

std::string read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("hil-output-folder-test-" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  return dir;
}

TEST(OutputFolder, IsStagedAndRenamedIntoPlace) {
  const auto final_dir = scratch("staged");
  hil::harness::OutputFolder folder(final_dir, false);
  std::ofstream(folder.file("a.txt")) << "a";
  EXPECT_FALSE(std::filesystem::exists(final_dir));
  folder.commit();
  EXPECT_EQ(read(final_dir / "a.txt"), "a");
  EXPECT_THROW(hil::harness::OutputFolder(final_dir, false), std::invalid_argument);
}

// A writer opened before the fork goes on in the copy, what it had buffered included; the parent's file
// keeps the parent's writes only.
TEST(OutputFolder, AFolderMovedAfterAForkTakesItsOpenWritersWithIt) {
  const auto parent_dir = scratch("parent"), child_dir = scratch("child");
  hil::harness::OutputFolder folder(parent_dir, false);
  std::ofstream log(folder.file("log.txt"), std::ios::binary);
  log << "written " << std::flush;
  log << "buffered ";  // not yet written at the fork
  std::ofstream(folder.file("closed.txt")) << "closed";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int status = 0;
    try {
      folder.move_after_fork(child_dir, false);
      log << "child" << std::flush;
      folder.commit();
    } catch (...) {
      status = 1;
    }
    ::_exit(status);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  log << "parent" << std::flush;
  folder.commit();
  EXPECT_EQ(read(child_dir / "log.txt"), "written buffered child");
  EXPECT_EQ(read(child_dir / "closed.txt"), "closed");
  EXPECT_EQ(read(parent_dir / "log.txt"), "written buffered parent");
}

TEST(OutputFolder, AFolderThatWritesNothingCannotMove) {
  hil::harness::OutputFolder nothing({}, false);
  EXPECT_THROW(nothing.move_after_fork(scratch("nowhere"), false), std::logic_error);
}

}  // namespace
