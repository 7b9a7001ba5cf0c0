#include "hil/device/fault_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hil::device {

namespace {

// Within each period the fault is active for the remainders r with r < duty · period: r < on_ns, with
// on_ns the smallest whole number not below duty · period, found with the same comparison.
int64_t on_length_ns(const hil::v1::Fault& f) {
  const double on = f.duty() * static_cast<double>(f.period_ns());
  if (!(on > 0)) return 0;
  if (on >= static_cast<double>(f.period_ns())) return f.period_ns();
  int64_t n = static_cast<int64_t>(std::ceil(on));
  while (n > 0 && !(static_cast<double>(n - 1) < on)) --n;
  while (static_cast<double>(n) < on) ++n;
  return std::min(n, f.period_ns());
}

int64_t window_end_ns(const hil::v1::Fault& f) {
  if (f.duration_ns() == 0 || f.start_ns() > kNeverNs - f.duration_ns()) return kNeverNs;
  return f.start_ns() + f.duration_ns();
}

}  // namespace

bool fault_window_active(const hil::v1::Fault& f, int64_t t_ns) {
  if (t_ns < f.start_ns()) return false;
  if (t_ns >= window_end_ns(f)) return false;
  if (f.period_ns() == 0) return true;
  return static_cast<double>((t_ns - f.start_ns()) % f.period_ns()) < f.duty() * static_cast<double>(f.period_ns());
}

int64_t next_fault_window_change_ns(const hil::v1::Fault& f, int64_t t_ns) {
  if (t_ns < f.start_ns()) return f.start_ns();
  const int64_t end_ns = window_end_ns(f);
  if (t_ns >= end_ns) return kNeverNs;
  if (f.period_ns() == 0) return end_ns;
  const int64_t on_ns = on_length_ns(f);
  if (on_ns >= f.period_ns()) return end_ns;
  const int64_t period_start_ns = t_ns - (t_ns - f.start_ns()) % f.period_ns();
  const int64_t next_ns = (t_ns - period_start_ns < on_ns) ? period_start_ns + on_ns : period_start_ns + f.period_ns();
  return std::min(next_ns, end_ns);
}

std::string fault_window_error(const hil::v1::Fault& f) {
  if (f.start_ns() < 0) return "start_ns must be >= 0";
  if (f.duration_ns() < 0) return "duration_ns must be >= 0";
  if (f.period_ns() < 0) return "period_ns must be >= 0";
  if (f.period_ns() > 0 && !(f.duty() > 0.0 && f.duty() <= 1.0)) return "duty must be in (0, 1] with a period";
  return {};
}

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
