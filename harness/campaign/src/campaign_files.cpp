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


}  // namespace hil::harness
