// Runs build/bin/hil as a user would and reads what it wrote.
#pragma once

#include <openssl/evp.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace hil::test {

inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
  double wall_s = 0;
};

// The test process's scratch folder: removed when the process ends with every test passed (a run
// folder is up to half a gigabyte), kept for reading when one failed or HIL_KEEP_TEST_OUTPUT is set.
class ScratchRoot {
 public:
  ScratchRoot() : dir_(std::filesystem::temp_directory_path() / ("hil-test-" + std::to_string(::getpid()))) {}
  ~ScratchRoot() {
    if (std::getenv("HIL_KEEP_TEST_OUTPUT") != nullptr || !::testing::UnitTest::GetInstance()->Passed()) return;
    std::error_code ignored;  // a test that mounted something inside reports its own failure
    std::filesystem::remove_all(dir_, ignored);
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

// A fresh folder for one test's outputs, under the process's scratch root.
inline std::filesystem::path scratch(const std::string& name) {
  static const ScratchRoot root;
  const auto dir = root.dir() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  return dir;
}

// Runs `hil ARGS` from the source folder as a user would; `prefix` goes before the command (e.g.
// "timeout -s INT 2" or an environment assignment). stdout and stderr land beside `work`.
inline CommandResult hil_command(const std::string& args, const std::filesystem::path& work, const std::string& prefix = "") {
  std::filesystem::create_directories(work.parent_path());
  const auto out = work.string() + ".stdout", err = work.string() + ".stderr";
  const std::string command = "cd " + std::string(HIL_SOURCE_DIR) + " && " + prefix + " " + std::string(HIL_BIN_DIR) + "/hil " + args +
                              " >" + out + " 2>" + err + " </dev/null";
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  CommandResult r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

// `hil run ARGS`.
inline CommandResult hil(const std::string& args, const std::filesystem::path& work, const std::string& prefix = "") {
  return hil_command("run " + args, work, prefix);
}

inline nlohmann::json summary(const std::filesystem::path& dir) {
  return nlohmann::json::parse(read_file(dir / "summary.json"));
}

inline std::string sha256_of(const std::filesystem::path& file) {
  const std::string data = read_file(file);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  EVP_Digest(data.data(), data.size(), digest, &size, EVP_sha256(), nullptr);
  std::ostringstream s;
  for (unsigned int i = 0; i < size; ++i) s << std::hex << std::setw(2) << std::setfill('0') << int(digest[i]);
  return s.str();
}

inline size_t line_count(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Writes `text` as a scenario file and runs it: it must be refused with exit 2, the message naming the
// file and then `expected` ("line: field: message"), and nothing written.
inline void expect_scenario_refused(const std::string& name, const std::string& text, const std::string& expected) {
  const auto dir = scratch("bad-" + name);
  const auto file = dir.string() + ".yaml";
  std::ofstream(file) << text;
  const auto out = dir / "out";
  const auto r = hil_command("run " + file + " --out " + out.string(), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(file + ":" + expected), std::string::npos) << "stderr: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << "nothing is written for bad input";
}

// A 4-MB tmpfs mounted on `dir` for the test's life (root only: mounted() says whether it worked), to
// fill up and see how a full disk is met.
class SmallDisk {
 public:
  explicit SmallDisk(const std::filesystem::path& dir) : dir_(dir) {
    std::filesystem::create_directories(dir);
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=4m") == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  // Fills the disk but for `room` bytes.
  void leave(size_t room) const {
    struct statvfs s {};
    ::statvfs(dir_.c_str(), &s);
    const size_t free = s.f_bavail * s.f_frsize;
    std::ofstream(dir_ / "filler", std::ios::binary) << std::string(free > room ? free - room : 0, 'x');
  }
  void unfill() const { std::filesystem::remove(dir_ / "filler"); }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
};

}  // namespace hil::test
