#include "branch_pipe.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace hil::harness {
namespace {

using Clock = std::chrono::steady_clock;
constexpr uint32_t kLargestRecord = 64u << 20;  // a report is a few kB; this is a broken peer

// A write to a pipe whose reader is gone raises SIGPIPE, which would end this process: it is blocked for
// the write, and one it raised is taken before the mask is restored (the write then fails with EPIPE).
class SigpipeBlocked {
 public:
  SigpipeBlocked() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
  }
  ~SigpipeBlocked() {
    if (!was_pending_) {
      const timespec now{0, 0};
      while (sigtimedwait(&pipe_, nullptr, &now) == SIGPIPE) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  SigpipeBlocked(const SigpipeBlocked&) = delete;
  SigpipeBlocked& operator=(const SigpipeBlocked&) = delete;

 private:
  sigset_t pipe_{}, old_{};
  bool was_pending_ = false;
};

bool write_all(int fd, const char* data, size_t size) {
  const SigpipeBlocked blocked;
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

// Reads exactly `size` bytes before `deadline`; false at the end of the pipe before the first byte.
bool read_all(int fd, char* data, size_t size, Clock::time_point deadline, bool end_allowed) {
  size_t got = 0;
  while (got < size) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) throw std::runtime_error("no message from the branch within its time limit");
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0 && errno != EINTR) throw std::runtime_error(std::string("poll on the branch's pipe failed: ") + std::strerror(errno));
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd, data + got, size - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(std::string("reading the branch's pipe failed: ") + std::strerror(errno));
    if (n == 0) {
      if (got == 0 && end_allowed) return false;
      throw std::runtime_error("the branch's pipe ended inside a message");
    }
    got += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

bool write_branch_record(int fd, char kind, const std::string& bytes) {
  const auto size = static_cast<uint32_t>(bytes.size());
  char head[5] = {kind, static_cast<char>(size & 0xff), static_cast<char>((size >> 8) & 0xff),
                  static_cast<char>((size >> 16) & 0xff), static_cast<char>(size >> 24)};
  return write_all(fd, head, sizeof head) && write_all(fd, bytes.data(), bytes.size());
}

std::optional<BranchRecord> read_branch_record(int fd, Clock::time_point deadline) {
  unsigned char head[5];
  if (!read_all(fd, reinterpret_cast<char*>(head), sizeof head, deadline, true)) return std::nullopt;
  const uint32_t size = head[1] | (head[2] << 8) | (head[3] << 16) | (static_cast<uint32_t>(head[4]) << 24);
  if (size > kLargestRecord) throw std::runtime_error("the branch sent a message of " + std::to_string(size) + " bytes");
  BranchRecord record;
  record.kind = static_cast<char>(head[0]);
  record.bytes.resize(size);
  read_all(fd, record.bytes.data(), size, deadline, false);
  return record;
}

Pipe::Pipe() {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  read = fds[0];
  write = fds[1];
}

Pipe::~Pipe() {
  close_read();
  close_write();
}

void Pipe::close_read() {
  if (read >= 0) ::close(read);
  read = -1;
}

void Pipe::close_write() {
  if (write >= 0) ::close(write);
  write = -1;
}

}  // namespace hil::harness
