// junit_check.py's report of a JUnit file ("tests=N failures=F" and the failed cases), or "" when the file
// is not valid JUnit (the reader refused it).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

namespace hil::test {

inline std::string junit_report(const std::filesystem::path& file) {
  const std::string command =
      "python3 " + std::string(HIL_SOURCE_DIR) + "/tests/harness/regression/junit_check.py " + file.string();
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return "";
  std::string out;
  char buffer[4096];
  while (size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  return ::pclose(pipe) == 0 ? out : "";
}

}  // namespace hil::test
