#include "hil/transport/link.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>
#include <vector>
#include <zmq.hpp>

namespace hil::transport {

Kind parse_kind(std::string_view text) {
  if (text == "inproc") return Kind::inproc;
  if (text == "ipc") return Kind::ipc;
  if (text == "tcp") return Kind::tcp;
  throw std::invalid_argument("transport must be one of inproc, ipc, tcp (got '" + std::string(text) + "')");
}

std::string_view to_string(Kind kind) {
  switch (kind) {
    case Kind::inproc: return "inproc";
    case Kind::ipc: return "ipc";
    case Kind::tcp: return "tcp";
  }
  return "?";
}

struct Context::Impl {
  zmq::context_t context{1};
};

Context::Context() : impl_(std::make_unique<Impl>()) {}
Context::~Context() = default;
void Context::shutdown() { impl_->context.shutdown(); }
void* Context::native() { return &impl_->context; }

namespace {
// What a forked process let go of: kept reachable (a leak checker sees no leak) and never destroyed.
std::vector<const void*>& abandoned_after_fork() {
  static auto* kept = new std::vector<const void*>;
  return *kept;
}
}  // namespace

void Context::renew_after_fork() {
  abandoned_after_fork().push_back(impl_.release());
  impl_ = std::make_unique<Impl>();
}

bool process_is_gone(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) == -1) return errno == ESRCH;
  // A zombie answers kill(pid, 0) but will never touch its folder again (a killed run whose parent
  // was killed too waits for a reaper that may never come).
  const auto fields = process_stat_fields(pid);
  return fields && !fields->empty() && (*fields)[0] == "Z";
}

std::optional<std::vector<std::string>> process_stat_fields(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  const std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  // The command name, in parentheses, may hold spaces and parentheses itself: it ends at the last ')'.
  const auto close = text.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream rest(text.substr(close + 1));
  std::vector<std::string> fields;
  for (std::string field; rest >> field;) fields.push_back(std::move(field));
  return fields;
}

namespace {
// The owner's pid of a scratch folder named hil-PID-XXXXXX, or 0 for any other name.
long scratch_owner(const std::string& name) {
  if (name.rfind("hil-", 0) != 0) return 0;
  const auto dash = name.find('-', 4);
  if (dash == std::string::npos || dash == 4 || name.size() != dash + 7) return 0;
  const std::string digits = name.substr(4, dash - 4);
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  return std::stol(digits);
}
}  // namespace

size_t remove_stale_scratch_dirs(const std::filesystem::path& parent) {
  size_t removed = 0;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(parent, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    const long owner = scratch_owner(it->path().filename().string());
    struct stat st {};
    // Only our own real folders (not a symlink planted in a shared /tmp), and only of a dead owner.
    if (owner == 0 || ::lstat(it->path().c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != ::geteuid()) continue;
    if (!process_is_gone(owner)) continue;
    std::error_code ignored;
    if (std::filesystem::remove_all(it->path(), ignored) > 0) ++removed;
  }
  return removed;
}

ScratchDir::ScratchDir() {
  const char* tmp = std::getenv("TMPDIR");
  const std::string parent = tmp && *tmp ? tmp : "/tmp";
  // A run killed with SIGKILL cannot remove its folder: the next run does.
  remove_stale_scratch_dirs(parent);
  std::string pattern = parent + "/hil-" + std::to_string(::getpid()) + "-XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw TransportError("cannot create a private folder for ipc endpoints from '" + pattern +
                         "': " + std::generic_category().message(errno));
  }
  path_ = pattern;
}

ScratchDir::~ScratchDir() {
  if (!owned_) return;
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

struct Link::Impl {
  zmq::socket_t socket;
  std::string endpoint;
  uint64_t frames_sent = 0, frames_received = 0, bytes_sent = 0, bytes_received = 0;
  explicit Impl(zmq::context_t& context) : socket(context, zmq::socket_type::dealer) {
    // Closing never waits for a peer that is gone.
    socket.set(zmq::sockopt::linger, 0);
    // Queue frames only on a live connection: a send to a peer that is gone (or never came) waits, and
    // send()'s timeout reports it, instead of the frame sitting in a queue nobody reads.
    socket.set(zmq::sockopt::immediate, 1);
    // Lockstep keeps at most a few frames in flight; never drop one because of a high-water mark.
    socket.set(zmq::sockopt::sndhwm, 0);
    socket.set(zmq::sockopt::rcvhwm, 0);
    // A connect that comes before its peer binds (a forked node's clone and its new harness) retries
    // soon: ZeroMQ's default of 100 ms would be most of a short run's wall time.
    socket.set(zmq::sockopt::reconnect_ivl, 10);
  }
};

Link::Link(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Link::Link(Link&&) noexcept = default;
Link& Link::operator=(Link&&) noexcept = default;
Link::~Link() = default;

std::string fresh_endpoint(Kind kind, const std::string& name, const ScratchDir* scratch) {
  switch (kind) {
    case Kind::inproc: {
      static std::atomic<uint64_t> counter{0};
      return "inproc://hil-" + name + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    }
    case Kind::ipc:
      if (scratch == nullptr) throw std::invalid_argument("ipc links need a scratch folder");
      return "ipc://" + (scratch->path() / (name + ".sock")).string();
    case Kind::tcp:
      return "tcp://127.0.0.1:*";  // the system picks a free port: parallel runs never collide
  }
  throw std::invalid_argument("unknown transport");
}

Link Link::listen(Context& context, Kind kind, const std::string& name, const ScratchDir* scratch) {
  try {
    return bind(context, fresh_endpoint(kind, name, scratch));
  } catch (const TransportError& e) {
    throw TransportError(std::string(e.what()) + " (link of node '" + name + "')");
  }
}

Link Link::bind(Context& context, const std::string& endpoint) {
  auto impl = std::make_unique<Impl>(*static_cast<zmq::context_t*>(context.native()));
  try {
    impl->socket.bind(endpoint);
    impl->endpoint = impl->socket.get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    throw TransportError("cannot bind " + endpoint + ": " + e.what());
  }
  return Link(std::move(impl));
}

Link Link::connect(Context& context, const std::string& endpoint) {
  auto impl = std::make_unique<Impl>(*static_cast<zmq::context_t*>(context.native()));
  try {
    impl->socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw TransportError("cannot connect to " + endpoint + ": " + e.what());
  }
  impl->endpoint = endpoint;
  return Link(std::move(impl));
}

const std::string& Link::endpoint() const { return impl_->endpoint; }

void Link::abandon_after_fork() { abandoned_after_fork().push_back(impl_.release()); }

namespace {
using Clock = std::chrono::steady_clock;

// What is left of `deadline`, in whole milliseconds (0 once it has passed).
std::chrono::milliseconds left_until(Clock::time_point deadline) {
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
  return std::max(left, std::chrono::milliseconds(0));
}
}  // namespace

bool Link::send(const hil::v1::Frame& frame, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  const size_t size = frame.ByteSizeLong();
  zmq::message_t message(size);
  if (!frame.SerializeToArray(message.data(), static_cast<int>(size))) {
    throw TransportError("cannot serialise a frame for " + impl_->endpoint);
  }
  for (;;) {
    try {
      // Never a blocking send: with no live peer it would wait forever (the peer's death is not an error
      // for a DEALER socket).
      if (impl_->socket.send(message, zmq::send_flags::dontwait)) {
        ++impl_->frames_sent;
        impl_->bytes_sent += size;
        return true;
      }
      const auto left = left_until(deadline);
      if (left.count() == 0) return false;
      zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLOUT, 0};
      zmq::poll(&item, 1, left);
    } catch (const zmq::error_t& e) {
      // A signal (SIGCONT after a stop, the user's Ctrl-C) is not a broken link: wait on.
      if (e.num() != EINTR) throw TransportError("send on " + impl_->endpoint + " failed: " + e.what());
    }
  }
}

void Link::send(const hil::v1::Frame& frame) {
  if (!send(frame, kSendTimeout)) {
    throw TransportError("no peer took a frame on " + impl_->endpoint + " within " +
                         std::to_string(kSendTimeout.count() / 1000) + " s (wall): the peer is gone");
  }
}

std::optional<hil::v1::Frame> Link::receive(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    try {
      zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
      if (zmq::poll(&item, 1, left_until(deadline)) == 0) return std::nullopt;
      zmq::message_t message;
      if (!impl_->socket.recv(message, zmq::recv_flags::dontwait)) {
        if (left_until(deadline).count() == 0) return std::nullopt;
        continue;
      }
      hil::v1::Frame frame;
      if (!frame.ParseFromArray(message.data(), static_cast<int>(message.size()))) {
        throw TransportError("malformed frame of " + std::to_string(message.size()) + " bytes on " +
                             impl_->endpoint);
      }
      ++impl_->frames_received;
      impl_->bytes_received += message.size();
      return frame;
    } catch (const zmq::error_t& e) {
      // A signal is retried within the timeout; the caller checks for Ctrl-C between waits.
      if (e.num() != EINTR) throw TransportError("receive on " + impl_->endpoint + " failed: " + e.what());
      if (left_until(deadline).count() == 0) return std::nullopt;
    }
  }
}

uint64_t Link::frames_sent() const { return impl_->frames_sent; }
uint64_t Link::frames_received() const { return impl_->frames_received; }
uint64_t Link::bytes_sent() const { return impl_->bytes_sent; }
uint64_t Link::bytes_received() const { return impl_->bytes_received; }

}  // namespace hil::transport
