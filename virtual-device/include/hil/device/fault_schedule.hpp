// When a fault of the unit acts on the device, and the FaultApplied records that confirm it
// (docs/fault-injection.md, "Time windows"; the window is hil/transport/fault_window.hpp's). The schedule evaluates each fault at the times its owner samples it (the
// analog grid, the ADC's clock edges), counts its activations, and writes one record when it first takes
// effect and, for a transient or intermittent one, one with `ended` when its last activation ends.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hil/transport/fault_window.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::device {

// The window's definition, shared with the firmware's host HAL (hil/transport/fault_window.hpp).
using hil::transport::fault_window_active;
using hil::transport::fault_window_error;
using hil::transport::kNeverNs;
using hil::transport::next_fault_window_change_ns;

class FaultSchedule {
 public:
  enum class Change { kNone, kStarted, kStopped };

  FaultSchedule() = default;
  explicit FaultSchedule(std::vector<hil::v1::Fault> faults);

  size_t size() const { return faults_.size(); }
  const hil::v1::Fault& fault(size_t i) const { return faults_[i].fault; }

  // Samples fault i at t_ns (non-decreasing for each fault): whether it turned on or off there. The
  // stop of its last activation writes the `ended` record, at record_t_ns (where the owner acted on it).
  Change evaluate(size_t i, int64_t t_ns, int64_t record_t_ns);
  Change evaluate(size_t i, int64_t t_ns) { return evaluate(i, t_ns, t_ns); }
  bool active(size_t i) const { return faults_[i].active; }
  // True from the first activation on: the owner confirms it (confirm) at that activation.
  bool confirmed(size_t i) const { return faults_[i].confirmed; }
  uint32_t activations(size_t i) const { return faults_[i].activations; }

  // The record of fault i taking effect at t_ns: where, and what it changed, in words with values.
  void confirm(size_t i, int64_t t_ns, std::string location, std::string what, int64_t old_value = 0,
               int64_t new_value = 0);

  // The records written since the last call, in time order (then by id).
  std::vector<hil::v1::FaultApplied> take_records();

 private:
  struct Entry {
    hil::v1::Fault fault;
    bool active = false;
    bool confirmed = false;
    uint32_t activations = 0;
    std::string location;
  };
  std::vector<Entry> faults_;
  std::vector<hil::v1::FaultApplied> records_;
};

}  // namespace hil::device
