// The faults of one run (docs/fault-injection.md): each routed to the part of the loop that applies it,
// the nodes' refusals turned into bad input, the confirmations collected into summary.json's `faults`.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hil/run/runner.hpp"
#include "hil/run/scenario.hpp"

namespace hil::harness {

// The scenario's faults by the part that applies each.
struct RoutedFaults {
  std::vector<hil::v1::Fault> device;    // Configure.injected_faults of the device node
  std::vector<hil::v1::Fault> firmware;  // ... of the firmware node
  std::vector<hil::v1::Fault> radio;     // the harness's radio channel (RadioLink::add_faults)
  // Configure.faults of each node: the scenario's node_crash / node_hang, then --inject-node-fault's.
  std::vector<NodeFaultRequest> nodes;
};

// Routes every fault of `scenario`, and appends the command line's node faults (`option_node_faults`).
RoutedFaults route_faults(const Scenario& scenario, const std::vector<NodeFaultRequest>& option_node_faults);

// Adds to `configure` (the Configure frame of node "rig", "device" or "firmware") what that node applies.
void add_node_faults(const RoutedFaults& routed, const std::string& node, hil::v1::Configure& configure);

// A node's Ready that rejects a fault is bad input: throws ConfigError naming the scenario file, the
// fault's line and field ("faults[2].target"), or OptionError naming the --fault; returns otherwise.
// A reason that starts with one of the entry's fields and ": " ("target: no symbol 'scan_rng'") names
// that field (and its line); any other names the entry.
void check_rejected_faults(const Scenario& scenario, const std::string& node, const hil::v1::Ready& ready);

// The confirmations of a run's faults, and what summary.json says of each.
class FaultLedger {
 public:
  explicit FaultLedger(const Scenario& scenario);

  // Confirmations that `from` ("device", "firmware", "radio channel") reported.
  void record(const std::string& from, const google::protobuf::RepeatedPtrField<hil::v1::FaultApplied>& applied);
  void record(const std::string& from, const std::vector<hil::v1::FaultApplied>& applied);

  // Virtual time each applier reached: a step's output came back whose end is this time.
  struct Reach {
    int64_t rig_ns = 0, device_ns = 0, firmware_ns = 0, harness_ns = 0;
  };
  // Writes summary["faults"] (absent without faults) and a warning for each fault that never took effect
  // because the run ended first (its node died, or it was stopped); returns one line for each fault that
  // should have been confirmed and was not (the run went past its start and its applier stayed alive):
  // a defect of the harness or of a node, which the run reports as an error.
  std::vector<std::string> report(const Reach& reach, const std::optional<NodeFailure>& failure,
                                  bool interrupted, nlohmann::json& summary) const;

 private:
  const Scenario& scenario_;
  std::map<uint32_t, hil::v1::FaultApplied> applied_, ended_;
  std::vector<std::string> problems_;  // confirmations that name no fault given to their reporter
};

}  // namespace hil::harness
