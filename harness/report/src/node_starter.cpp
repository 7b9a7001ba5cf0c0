// NodeStarter: node processes cloned by a fork server per program, or executed (docs/protocol.md,
// "Fork servers").
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>

#include "hil/report/child_process.hpp"
#include "hil/transport/fork_server.hpp"

namespace hil::harness {
namespace {

// A program that is a fork server says so within this; one that is not usually exits at once on the
// unknown option. Every later answer of a server comes within the same bound or the server is given up.
constexpr int kAnswerTimeoutMs = 10'000;

bool send_all(int fd, const std::string& bytes) {
  size_t at = 0;
  while (at < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<size_t>(n);
  }
  return true;
}

// Reads exactly `size` bytes, waiting at most kAnswerTimeoutMs for each part; false on a timeout, an
// error or the end of the stream.
bool receive_all(int fd, void* data, size_t size) {
  auto* p = static_cast<char*>(data);
  while (size > 0) {
    pollfd ready{fd, POLLIN, 0};
    const int r = ::poll(&ready, 1, kAnswerTimeoutMs);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    const ssize_t n = ::recv(fd, p, size, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

struct NodeStarter::Server {
  std::string program;
  std::optional<ChildProcess> process;  // empty: the program is no fork server, or its server failed
  int fd = -1;                          // this side of the control socket

  ~Server() { stop(); }
  void stop() {
    if (fd >= 0) ::close(fd);  // the server exits on the end of its socket
    fd = -1;
    process.reset();           // and is killed and reaped if it has not
  }
};

NodeStarter::NodeStarter() = default;
NodeStarter::~NodeStarter() = default;

NodeStarter::Server* NodeStarter::server_for(const std::string& program) {
  for (auto& s : servers_) {
    if (s->program == program) return s.get();
  }
  auto server = std::make_unique<Server>();
  server->program = program;
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) == 0) {
    try {
      ChildLimits limits;
      limits.control_fd = sv[1];
      server->process.emplace(std::vector<std::string>{program, hil::transport::kForkServerFlag}, limits);
      server->fd = sv[0];
    } catch (const ChildError&) {
      ::close(sv[0]);
    }
    ::close(sv[1]);
  }
  char hello[sizeof hil::transport::kForkServerHello] = {};
  if (server->fd < 0 || !receive_all(server->fd, hello, sizeof hello) ||
      std::memcmp(hello, hil::transport::kForkServerHello, sizeof hello) != 0) {
    server->stop();  // not a fork server (an older or foreign build): its nodes are executed
  }
  servers_.push_back(std::move(server));
  return servers_.back().get();
}

ChildProcess NodeStarter::start(const std::vector<std::string>& argv) {
  if (argv.empty()) throw ChildError("cannot start a node process: no program given");
  Server* server = server_for(argv.front());
  if (server->process && server->process->poll()) {
    // Ended between two trials (killed from outside): no clone can have been made, so exec is safe.
    std::cerr << "warning: the fork server of " << argv.front() << " " << describe_exit(*server->process->poll())
              << "; its nodes are started by exec from now on\n";
    server->stop();
  }
  if (!server->process) {
    ++executed_;
    return ChildProcess(argv, ChildLimits{});
  }
  int32_t reply = 0;
  unsigned char bytes[4];
  const bool answered = send_all(server->fd, hil::transport::encode_fork_request(argv)) &&
                        receive_all(server->fd, bytes, sizeof bytes);
  if (answered) reply = static_cast<int32_t>(hil::transport::decode_le32(bytes));
  if (reply > 0) {
    ++cloned_;
    return ChildProcess::adopt(reply);
  }
  // Not fallen back on: a clone may have been made whose pid did not come back.
  const std::string why = !answered ? "its fork server " + (server->process->poll() ? describe_exit(*server->process->poll())
                                                                                    : std::string("did not answer"))
                                    : std::string("clone: ") + std::strerror(-reply);
  server->stop();
  throw ChildError("cannot start " + argv.front() + ": " + why);
}

}  // namespace hil::harness
