#include "campaign_files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "hil/report/file_io.hpp"
#include "hil/run/runner.hpp"

namespace hil::harness {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& step, const fs::path& file, int error) {
  throw std::runtime_error(step + " " + file.string() + " failed: " + std::strerror(error));
}

// name.partial.ext beside the file: a tool that goes by the extension (rsvg-convert) still can.
fs::path staging_name(const fs::path& file) {
  return file.parent_path() / (file.stem().string() + ".partial" + file.extension().string());
}

void write_all(const fs::path& file, const std::string& bytes) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("creating", file, errno);
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      fail("writing", file, error);
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) fail("closing", file, errno);
}

// The data on disk before the rename makes it visible, and the rename on disk before we go on.
void sync_and_rename(const fs::path& staged, const fs::path& file) {
  const int fd = ::open(staged.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("opening", staged, errno);
  if (::fdatasync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail("syncing", file, error);
  }
  if (::close(fd) != 0) fail("closing", file, errno);
  if (::rename(staged.c_str(), file.c_str()) != 0) fail("renaming into", file, errno);
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) fail("opening the folder of", file, errno);
  const int synced = ::fsync(dir_fd), error = errno;
  ::close(dir_fd);
  if (synced != 0) fail("syncing the folder of", file, error);
}

}  // namespace

FolderLock::FolderLock(const fs::path& dir) {
  const fs::path file = dir / kLockFileName;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("opening", file, errno);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK) fail("locking", file, error);
    throw UsageError(in_use(dir, holder(dir).value_or(0)));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    fail("writing", file, error);
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the lock
}

std::optional<pid_t> FolderLock::holder(const fs::path& dir) {
  const fs::path file = dir / kLockFileName;
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::optional<pid_t> pid;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    char text[32] = {};
    const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
    pid = n > 0 ? static_cast<pid_t>(std::atol(text)) : 0;
  }
  ::close(fd);
  return pid;
}

std::string FolderLock::in_use(const fs::path& dir, pid_t pid) {
  return "campaign folder " + dir.string() + " is in use by another hil campaign (PID " +
         (pid > 0 ? std::to_string(pid) : std::string("unknown")) + "); wait for it to end or choose another --out";
}

void write_durably(const fs::path& file, const std::string& bytes) {
  write_staged(file, [&](const fs::path& staged) { write_all(staged, bytes); });
}

void write_staged(const fs::path& file, const std::function<void(const fs::path&)>& write) {
  const fs::path staged = staging_name(file);
  try {
    write(staged);
    sync_and_rename(staged, file);
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove(staged, ignored);
    const std::string what = e.what();
    // Our own steps name the file already; the report library's name the staging file.
    if (what.find(file.string()) != std::string::npos) throw;
    throw std::runtime_error("writing " + file.string() + " failed: " + what);
  }
}

void remove_staging_files(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".partial.") != std::string::npos || name.ends_with(".partial")) fs::remove(entry.path());
  }
}

}  // namespace hil::harness
