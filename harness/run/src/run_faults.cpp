#include "hil/run/run_faults.hpp"

#include <iomanip>
#include <sstream>

#include "hil/run/fault_section.hpp"

namespace hil::harness {
namespace {

nlohmann::json seconds_or_null(int64_t ns) {
  return ns > 0 ? nlohmann::json(static_cast<double>(ns) / 1e9) : nlohmann::json(nullptr);
}

std::string seconds_text(int64_t ns) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(6) << static_cast<double>(ns) / 1e9 << " s";
  return s.str();
}

std::string applier_name(FaultApplier a) {
  switch (a) {
    case FaultApplier::device: return "device";
    case FaultApplier::firmware: return "firmware";
    case FaultApplier::radio: return "radio channel";
    case FaultApplier::node: return "harness";
  }
  return "";
}

// The kinds whose confirmation's old_value / new_value mean something: a memory byte or bit, a register bit.
bool has_old_and_new(const std::string& kind) {
  return kind == "ram_bit_flip" || kind == "nvm_bit_flip" || kind == "nvm_byte_write" || kind.starts_with("adc_sar_bit_stuck_");
}

// "fault 2 (sensor_stuck_at on gyro_y at 1.300000 s)"
std::string fault_name(const ScenarioFault& f) {
  return "fault " + std::to_string(f.fault.id()) + " (" + f.kind + " on " + f.fault.target() + " at " +
         seconds_text(f.fault.start_ns()) + ")";
}

}  // namespace

RoutedFaults route_faults(const Scenario& scenario, const std::vector<NodeFaultRequest>& option_node_faults) {
  RoutedFaults routed;
  for (const auto& f : scenario.faults) {
    switch (fault_applier(f)) {
      case FaultApplier::device: routed.device.push_back(f.fault); break;
      case FaultApplier::firmware: routed.firmware.push_back(f.fault); break;
      case FaultApplier::radio: routed.radio.push_back(f.fault); break;
      case FaultApplier::node: {
        // The same NodeFault --inject-node-fault gives: the node acts in the first step whose end reaches it.
        NodeFaultRequest request;
        request.node = f.node;
        request.fault.set_kind(f.kind == "node_crash" ? hil::v1::NodeFault::KIND_CRASH : hil::v1::NodeFault::KIND_HANG);
        request.fault.set_at_t_ns(f.fault.start_ns());
        routed.nodes.push_back(request);
        break;
      }
    }
  }
  routed.nodes.insert(routed.nodes.end(), option_node_faults.begin(), option_node_faults.end());
  return routed;
}

void add_node_faults(const RoutedFaults& routed, const std::string& node, hil::v1::Configure& configure) {
  for (const auto& f : routed.nodes) {
    if (f.node == node) *configure.add_faults() = f.fault;
  }
  const std::vector<hil::v1::Fault>* unit = node == "device" ? &routed.device : node == "firmware" ? &routed.firmware : nullptr;
  if (unit == nullptr) return;
  for (const auto& f : *unit) *configure.add_injected_faults() = f;
}

void check_rejected_faults(const Scenario& scenario, const std::string& node, const hil::v1::Ready& ready) {
  if (ready.rejected_faults().empty()) return;
  const auto& rejected = ready.rejected_faults(0);
  // A reason that starts with a field of the entry ("target: no symbol 'scan_rng'") is about that field.
  std::string field, reason = rejected.reason();
  for (const char* f : {"kind", "target", "start_s", "duration_s", "period_s", "duty", "value", "rate_per_s", "bit",
                        "offset", "parameters"}) {
    if (reason.starts_with(std::string(f) + ": ")) {
      field = f;
      reason = reason.substr(field.size() + 2);
      break;
    }
  }
  const std::string message = node + " node: " + reason;
  if (rejected.id() >= scenario.faults.size()) {
    throw std::runtime_error("node '" + node + "' rejected fault " + std::to_string(rejected.id()) +
                             ", which the scenario does not have: " + rejected.reason());
  }
  const ScenarioFault& f = scenario.faults[rejected.id()];
  if (f.line == 0) {
    throw OptionError("--fault '" + fault_option_text(f) + "': " + (field.empty() ? "" : field + ": ") + message);
  }
  // The file's faults come first: the fault's index in the list is its id.
  const std::string entry = "faults[" + std::to_string(rejected.id()) + "]";
  const auto line = f.field_lines.find(field);
  throw ConfigError(scenario.file, line != f.field_lines.end() ? line->second : f.line,
                    field.empty() ? entry : entry + "." + field, message);
}

FaultLedger::FaultLedger(const Scenario& scenario) : scenario_(scenario) {}

void FaultLedger::record(const std::string& from, const std::vector<hil::v1::FaultApplied>& applied) {
  for (const auto& a : applied) {
    const ScenarioFault* f = a.id() < scenario_.faults.size() ? &scenario_.faults[a.id()] : nullptr;
    if (f == nullptr || applier_name(fault_applier(*f)) != from) {
      problems_.push_back(from + " confirmed fault " + std::to_string(a.id()) + ", which it was not given");
      continue;
    }
    // The first of each: a node reports one of each (docs/fault-injection.md).
    (a.ended() ? ended_ : applied_).emplace(a.id(), a);
  }
}

void FaultLedger::record(const std::string& from, const google::protobuf::RepeatedPtrField<hil::v1::FaultApplied>& applied) {
  if (applied.empty()) return;
  record(from, std::vector<hil::v1::FaultApplied>(applied.begin(), applied.end()));
}

std::vector<std::string> FaultLedger::report(const Reach& reach, const std::optional<NodeFailure>& failure,
                                             bool interrupted, nlohmann::json& summary) const {
  std::vector<std::string> problems = problems_;
  if (scenario_.faults.empty()) return problems;
  nlohmann::json list = nlohmann::json::array();
  bool node_fault_took_effect = false;  // only the first node fault can: the run stops at it
  for (const auto& f : scenario_.faults) {
    const auto& fault = f.fault;
    const FaultApplier applier = fault_applier(f);
    nlohmann::json entry = {{"id", fault.id()},
                            {"kind", f.kind},
                            {"target", fault.target()},
                            {"line", f.line > 0 ? nlohmann::json(f.line) : nlohmann::json(nullptr)},
                            {"option", fault_option_text(f)},
                            {"applier", applier_name(applier)},
                            {"start_s", static_cast<double>(fault.start_ns()) / 1e9},
                            {"duration_s", seconds_or_null(fault.duration_ns())},
                            {"period_s", seconds_or_null(fault.period_ns())},
                            {"duty", fault.period_ns() > 0 ? nlohmann::json(fault.duty()) : nlohmann::json(nullptr)}};
    for (const auto& p : fault_parameter_fields(f.kind)) {
      if (p == "value") entry["value"] = fault.value();
      if (p == "rate_per_s") entry["rate_per_s"] = fault.rate_per_s();
      if (p == "bit") entry["bit"] = fault.has_bit() ? nlohmann::json(fault.bit()) : nlohmann::json(nullptr);  // null: drawn
      if (p == "offset") entry["offset"] = fault.offset();  // -1: random (drawn by its applier, see applied.location)
      if (p == "parameters") entry["parameters"] = std::vector<double>(fault.parameters().begin(), fault.parameters().end());
    }
    entry["draw_seed"] = fault.draw_seed();
    entry["applied"] = nullptr;
    entry["ended"] = nullptr;

    // The applier's reach, and whether it died before the fault's start.
    const std::string node = applier == FaultApplier::device     ? "device"
                             : applier == FaultApplier::firmware ? "firmware"
                             : applier == FaultApplier::node     ? f.node
                                                                 : "";
    const int64_t reached = node == "device" ? reach.device_ns : node == "firmware" ? reach.firmware_ns
                            : node == "rig"  ? reach.rig_ns : reach.harness_ns;
    std::optional<hil::v1::FaultApplied> applied, ended;
    if (applier == FaultApplier::node) {
      // The harness's supervision confirms a node fault: the node it names failed, in the step that reached it.
      if (failure && failure->node() == f.node && !node_fault_took_effect) {
        hil::v1::FaultApplied a;
        a.set_t_ns(fault.start_ns());
        a.set_location("node " + f.node);
        // The confirmation is part of a campaign's result line: without the pid, which differs per run.
        a.set_what(without_node_pid(failure->what()));
        applied = a;
        node_fault_took_effect = true;
      }
    } else {
      if (const auto it = applied_.find(fault.id()); it != applied_.end()) applied = it->second;
      if (const auto it = ended_.find(fault.id()); it != ended_.end()) ended = it->second;
    }
    if (applied) {
      entry["applied"] = {{"t_s", static_cast<double>(applied->t_ns()) / 1e9},
                          {"location", applied->location()},
                          {"what", applied->what()},
                          {"old_value", has_old_and_new(f.kind) ? nlohmann::json(applied->old_value()) : nlohmann::json(nullptr)},
                          {"new_value", has_old_and_new(f.kind) ? nlohmann::json(applied->new_value()) : nlohmann::json(nullptr)}};
    }
    if (ended) entry["ended"] = {{"t_s", static_cast<double>(ended->t_ns()) / 1e9}, {"activations", ended->activations()}};
    list.push_back(entry);
    if (applied) continue;

    // Not confirmed: the run ended before its applier got past its start (a warning), or it got past and
    // said nothing (an error). A node fault is past when its node answered a step whose end reaches it.
    const bool past_start = applier == FaultApplier::node ? reached > 0 && reached >= fault.start_ns()
                                                          : reached > fault.start_ns();
    if (past_start) {
      problems.push_back(fault_name(f) + ": the " + applier_name(applier) + " went past its start (to " +
                         seconds_text(reached) + ") and did not confirm it");
      continue;
    }
    std::string why = failure ? "node '" + failure->node() + "' failed at " + seconds_text(failure->t_ns())
                      : interrupted ? "the run was interrupted at " + seconds_text(reach.harness_ns)
                                    : "the run ended at " + seconds_text(reach.harness_ns);
    summary["warnings"].push_back(fault_name(f) + " never took effect: " + why + ", before its start");
  }
  summary["faults"] = list;
  return problems;
}

}  // namespace hil::harness
