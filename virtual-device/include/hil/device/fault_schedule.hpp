// When a fault of the unit acts, and the FaultApplied records that confirm it (docs/fault-injection.md,
// "Time windows"). A fault is active at virtual time t when
//   t >= start_ns, and (duration_ns == 0 or t < start_ns + duration_ns), and
//   (period_ns == 0 or (t - start_ns) mod period_ns < duty * period_ns),
// the same on every node. The schedule evaluates each fault at the times its owner samples it (the
// analog grid, the ADC's clock edges), counts its activations, and writes one record when it first takes
// effect and, for a transient or intermittent one, one with `ended` when its last activation ends.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hil/v1/frames.pb.h"

namespace hil::device {

inline constexpr int64_t kNeverNs = std::numeric_limits<int64_t>::max();

// Whether the fault's window holds at t_ns (the contract above).
bool fault_window_active(const hil::v1::Fault& fault, int64_t t_ns);

// The first time after t_ns at which fault_window_active may change; kNeverNs when it never does.
int64_t next_fault_window_change_ns(const hil::v1::Fault& fault, int64_t t_ns);

// Empty, or what is wrong with the fault's window (a negative time, a duty outside (0, 1]).
std::string fault_window_error(const hil::v1::Fault& fault);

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
