#include "hil/device/fault_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hil::device {

FaultSchedule::FaultSchedule(std::vector<hil::v1::Fault> faults) {
  faults_.reserve(faults.size());
  for (auto& f : faults) faults_.push_back(Entry{std::move(f)});
}

FaultSchedule::Change FaultSchedule::evaluate(size_t i, int64_t t_ns, int64_t record_t_ns) {
  Entry& e = faults_[i];
  const bool now = fault_window_active(e.fault, t_ns);
  if (now == e.active) return Change::kNone;
  e.active = now;
  if (now) {
    ++e.activations;
    return Change::kStarted;
  }
  // Its last activation when no later one follows (a permanent intermittent fault has no last one).
  bool another = false;
  for (int64_t t = next_fault_window_change_ns(e.fault, t_ns); t != kNeverNs; t = next_fault_window_change_ns(e.fault, t)) {
    if (fault_window_active(e.fault, t)) {
      another = true;
      break;
    }
  }
  if (!another && e.confirmed) {
    hil::v1::FaultApplied r;
    r.set_id(e.fault.id());
    r.set_t_ns(record_t_ns);
    r.set_ended(true);
    r.set_location(e.location);
    r.set_what("ended after " + std::to_string(e.activations) + (e.activations == 1 ? " activation" : " activations"));
    r.set_activations(e.activations);
    records_.push_back(std::move(r));
  }
  return Change::kStopped;
}

void FaultSchedule::confirm(size_t i, int64_t t_ns, std::string location, std::string what, int64_t old_value,
                            int64_t new_value) {
  Entry& e = faults_[i];
  e.confirmed = true;
  e.location = location;
  hil::v1::FaultApplied r;
  r.set_id(e.fault.id());
  r.set_t_ns(t_ns);
  r.set_location(std::move(location));
  r.set_what(std::move(what));
  r.set_old_value(old_value);
  r.set_new_value(new_value);
  records_.push_back(std::move(r));
}

std::vector<hil::v1::FaultApplied> FaultSchedule::take_records() {
  std::stable_sort(records_.begin(), records_.end(), [](const auto& a, const auto& b) {
    return a.t_ns() != b.t_ns() ? a.t_ns() < b.t_ns() : a.id() < b.id();
  });
  return std::exchange(records_, {});
}

}  // namespace hil::device
