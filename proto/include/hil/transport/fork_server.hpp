// A node program as a fork server (docs/protocol.md, "Fork servers"): started once with --fork-server,
// it makes each new node process by cloning itself instead of being executed again, so that a campaign's
// thousands of node starts do not each load and link the program's libraries. The clone is a child of
// the fork server's own parent (CLONE_PARENT): the harness supervises and reaps it as if it had started
// it itself. The node program's own code runs only after the clone, from its first line of main.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hil::transport {

// argv[1] of a node program that is to serve forks; its control socket is file descriptor 3.
inline constexpr const char* kForkServerFlag = "--fork-server";
inline constexpr int kForkServerFd = 3;
// What the fork server writes first on its socket, once it is loaded and ready.
inline constexpr char kForkServerHello[8] = {'H', 'I', 'L', 'F', 'O', 'R', 'K', '1'};
// The largest request a fork server reads (its argv, NUL-separated).
inline constexpr uint32_t kForkRequestMaxBytes = 1u << 20;

// First thing in a node program's main. Returns at once unless argv[1] is --fork-server. Then serves
// requests on fd 3 until the socket is closed (and exits 0), and returns only in each new node process,
// with argc and argv replaced by the request's.
void serve_forks_if_asked(int& argc, char**& argv);

// A request's bytes: the length (uint32, little-endian) and the arguments, each ended by a NUL.
std::string encode_fork_request(const std::vector<std::string>& argv);

// A uint32 as the wire carries it (a request's length; a reply, the int32 pid or negated errno): four
// bytes, little-endian, and back.
std::string encode_le32(uint32_t value);
uint32_t decode_le32(const unsigned char* bytes);

}  // namespace hil::transport
