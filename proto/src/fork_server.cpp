#include "hil/transport/fork_server.hpp"

#include <sched.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace hil::transport {
namespace {

bool read_all(int fd, void* data, size_t size) {
  auto* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t n = ::read(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

bool write_all(int fd, const void* data, size_t size) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

// The arguments of a request body (each ended by a NUL); empty when the body is malformed.
std::vector<std::string> split_arguments(const std::string& body) {
  std::vector<std::string> args;
  if (body.empty() || body.back() != '\0') return args;
  for (size_t from = 0; from < body.size();) {
    const size_t end = body.find('\0', from);
    args.emplace_back(body, from, end - from);
    from = end + 1;
  }
  return args;
}

// A fork of this process whose parent is this process's parent. glibc's fork() cannot do that, so the
// raw system call: this process is single-threaded and holds no lock while it waits on its socket, and
// glibc asks the kernel for the pid and thread id where it matters (getpid, raise), so the clone is as
// sound as a fork's child.
pid_t clone_as_sibling() {
  return static_cast<pid_t>(::syscall(SYS_clone, CLONE_PARENT | SIGCHLD, nullptr, nullptr, nullptr, nullptr));
}

}  // namespace

std::string encode_le32(uint32_t value) {
  return {static_cast<char>(value & 0xFF), static_cast<char>(value >> 8 & 0xFF), static_cast<char>(value >> 16 & 0xFF),
          static_cast<char>(value >> 24 & 0xFF)};
}

uint32_t decode_le32(const unsigned char* bytes) {
  return static_cast<uint32_t>(bytes[0]) | static_cast<uint32_t>(bytes[1]) << 8 | static_cast<uint32_t>(bytes[2]) << 16 |
         static_cast<uint32_t>(bytes[3]) << 24;
}

std::string encode_fork_request(const std::vector<std::string>& argv) {
  std::string body;
  for (const auto& a : argv) {
    body += a;
    body += '\0';
  }
  return encode_le32(static_cast<uint32_t>(body.size())) + body;
}

void serve_forks_if_asked(int& argc, char**& argv) {
  if (argc < 2 || std::strcmp(argv[1], kForkServerFlag) != 0) return;
  // The harness decides how a run ends on Ctrl-C, as for the nodes (exit_with_parent).
  std::signal(SIGINT, SIG_IGN);
  if (!write_all(kForkServerFd, kForkServerHello, sizeof kForkServerHello)) std::_Exit(1);
  for (;;) {
    unsigned char length[4];
    if (!read_all(kForkServerFd, length, sizeof length)) std::_Exit(0);  // the harness is done
    const uint32_t n = decode_le32(length);
    if (n == 0 || n > kForkRequestMaxBytes) std::_Exit(2);
    std::string body(n, '\0');
    if (!read_all(kForkServerFd, body.data(), n)) std::_Exit(0);
    std::vector<std::string> args = split_arguments(body);
    if (args.empty()) std::_Exit(2);
    std::fflush(nullptr);
    const pid_t pid = clone_as_sibling();
    if (pid == 0) {
      ::close(kForkServerFd);
      // Kept for the life of the node process: main's argv points into it.
      static std::vector<std::string> kept;
      static std::vector<char*> pointers;
      kept = std::move(args);
      for (auto& a : kept) pointers.push_back(a.data());
      pointers.push_back(nullptr);
      argc = static_cast<int>(kept.size());
      argv = pointers.data();
      return;
    }
    // The new process's pid, or the clone's errno negated.
    const std::string reply = encode_le32(static_cast<uint32_t>(pid > 0 ? pid : -errno));
    if (!write_all(kForkServerFd, reply.data(), reply.size())) std::_Exit(0);
  }
}

}  // namespace hil::transport
