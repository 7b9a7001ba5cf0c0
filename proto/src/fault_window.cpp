#include "hil/transport/fault_window.hpp"

#include <algorithm>
#include <cmath>

namespace hil::transport {

std::int64_t fault_on_ns_per_period(const hil::v1::Fault& f) {
  // The smallest whole number not below duty · period, found with the comparison fault_window_active
  // makes, so that the two agree to the nanosecond.
  const double on = f.duty() * static_cast<double>(f.period_ns());
  if (!(on > 0)) return 0;
  if (on >= static_cast<double>(f.period_ns())) return f.period_ns();
  auto n = static_cast<std::int64_t>(std::ceil(on));
  while (n > 0 && !(static_cast<double>(n - 1) < on)) --n;
  while (static_cast<double>(n) < on) ++n;
  return std::min(n, f.period_ns());
}

std::int64_t fault_window_end_ns(const hil::v1::Fault& f) {
  if (f.duration_ns() <= 0 || f.start_ns() > kNeverNs - f.duration_ns()) return kNeverNs;
  return f.start_ns() + f.duration_ns();
}

bool fault_window_active(const hil::v1::Fault& f, std::int64_t t_ns) {
  if (t_ns < f.start_ns() || t_ns >= fault_window_end_ns(f)) return false;
  if (f.period_ns() <= 0) return true;
  return static_cast<double>((t_ns - f.start_ns()) % f.period_ns()) < f.duty() * static_cast<double>(f.period_ns());
}

std::int64_t next_fault_window_change_ns(const hil::v1::Fault& f, std::int64_t t_ns) {
  if (t_ns < f.start_ns()) return f.start_ns();
  const std::int64_t end_ns = fault_window_end_ns(f);
  if (t_ns >= end_ns) return kNeverNs;
  if (f.period_ns() <= 0) return end_ns;
  const std::int64_t on_ns = fault_on_ns_per_period(f);
  if (on_ns >= f.period_ns()) return end_ns;
  const std::int64_t period_start_ns = t_ns - (t_ns - f.start_ns()) % f.period_ns();
  const std::int64_t next_ns = t_ns - period_start_ns < on_ns ? period_start_ns + on_ns : period_start_ns + f.period_ns();
  return std::min(next_ns, end_ns);
}

std::string fault_window_error(const hil::v1::Fault& f) {
  if (f.start_ns() < 0) return "start_ns must be >= 0";
  if (f.duration_ns() < 0) return "duration_ns must be >= 0";
  if (f.period_ns() < 0) return "period_ns must be >= 0";
  if (f.period_ns() > 0 && !(f.duty() > 0.0 && f.duty() <= 1.0)) return "duty must be in (0, 1] with a period";
  return {};
}

}  // namespace hil::transport
