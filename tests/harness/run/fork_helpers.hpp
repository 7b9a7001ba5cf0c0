// What the tests of forked and branched runs share: the 2-s rotation they fork, the data files a fork
// must leave unchanged, and the check that no node process is left.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "../process_table.hpp"
#include "../run_helpers.hpp"
#include "hil/run/fault_section.hpp"
#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::test {

// Every file a run writes that holds what the nodes did (summary.json also holds wall times).
inline const std::vector<std::string> kForkDataFiles = {"samples.csv", "truth.csv", "radio.bin", "radio.pcapng", "pose.csv", "nvm.bin"};

// The 60°, 1-Hz rotation for 2 s at seed 5, with `faults` in --fault syntax.
inline hil::harness::Scenario fork_scenario(const std::vector<std::string>& faults = {}) {
  const std::filesystem::path source = HIL_SOURCE_DIR;
  auto s = hil::harness::load_scenario(source / "scenarios/rotation_60deg_1hz.yaml", source / "virtual-device/profiles", 5);
  s.duration_s = 2;
  std::vector<hil::harness::ScenarioFault> options;
  for (const auto& f : faults) options.push_back(hil::harness::parse_fault_option(f));
  if (!options.empty()) hil::harness::add_faults(s, options);
  return s;
}

// A run into `dir` over `transport`, without plots, with the build's node programs.
inline hil::harness::RunOptions fork_run_options(const std::filesystem::path& dir, hil::transport::Kind transport) {
  hil::harness::RunOptions o;
  o.transport = transport;
  o.out_dir = dir;
  o.plots = false;
  o.node_bin_dir = HIL_BIN_DIR;
  o.node_timeout_s = 20;
  return o;
}

inline void expect_same_data_files(const std::filesystem::path& a, const std::filesystem::path& b) {
  for (const auto& name : kForkDataFiles) {
    ASSERT_TRUE(std::filesystem::exists(a / name)) << a / name;
    EXPECT_TRUE(read_file(a / name) == read_file(b / name)) << name << " differs between " << a << " and " << b;
  }
}

// No process of the run is left: the clones were stopped and reaped by their parents, which were reaped.
inline void expect_no_node_left() {
  for (const auto& child : children_of(::getpid())) {
    EXPECT_NE(child.comm.rfind("hil-", 0), 0u) << "left behind: " << child.comm << " (pid " << child.pid << ")";
  }
}

}  // namespace hil::test
