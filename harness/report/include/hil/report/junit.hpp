// The one JUnit XML writer of the harness (campaign pass criteria, regression suites): the subset that
// CI servers read (GitLab, Jenkins, GitHub's test reporters): a testsuite of testcases, each passed or with
// one failure message.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hil::harness {

struct JunitCase {
  std::string classname, name;
  std::optional<std::string> failure;  // the failure's message; none: passed
};

struct JunitSuite {
  std::string name;
  std::vector<JunitCase> cases;
  size_t failures() const;
};

// The suite as a JUnit XML document.
std::string junit_xml(const JunitSuite& suite);
// Written beside and renamed; throws std::runtime_error naming the file when it cannot be written.
void write_junit(const std::filesystem::path& file, const JunitSuite& suite);

}  // namespace hil::harness
