// The test's view of the process table (/proc): a process's parent, state and command name.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace hil::test {

struct ProcessEntry {
  pid_t pid = 0, ppid = 0;
  char state = 0;    // R, S, Z (a zombie, not yet reaped), ...
  std::string comm;  // the command name
};

// /proc/PID/stat's "pid (comm) state ppid ..."; nullopt when the process is gone.
inline std::optional<ProcessEntry> process_entry(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto open = stat.find('('), close = stat.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close + 2 > stat.size()) return std::nullopt;
  ProcessEntry e;
  e.pid = pid;
  e.comm = stat.substr(open + 1, close - open - 1);
  std::istringstream rest(stat.substr(close + 2));
  rest >> e.state >> e.ppid;
  return e;
}

// The processes whose parent is `parent`.
inline std::vector<ProcessEntry> children_of(pid_t parent) {
  std::vector<ProcessEntry> children;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto e = process_entry(static_cast<pid_t>(std::stol(name)));
    if (e && e->ppid == parent) children.push_back(*e);
  }
  return children;
}

// Its command line, the arguments joined by NUL bytes.
inline std::string command_line(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace hil::test
