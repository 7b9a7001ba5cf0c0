// When a fault of the unit acts (docs/fault-injection.md, "Time windows"): one definition for every part
// of the loop that applies faults (the device node, the firmware's host HAL). A fault is active at t when
//   t >= start_ns, and (duration_ns == 0 or t < start_ns + duration_ns), and
//   (period_ns == 0 or (t - start_ns) mod period_ns < duty * period_ns).
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "hil/v1/frames.pb.h"

namespace hil::transport {

inline constexpr std::int64_t kNeverNs = std::numeric_limits<std::int64_t>::max();

// Whether the fault's window holds at t_ns (the definition above).
bool fault_window_active(const hil::v1::Fault& fault, std::int64_t t_ns);

// The first time after t_ns at which fault_window_active may change; kNeverNs when it never does.
std::int64_t next_fault_window_change_ns(const hil::v1::Fault& fault, std::int64_t t_ns);

// The end of the window (start + duration), kNeverNs for a permanent fault.
std::int64_t fault_window_end_ns(const hil::v1::Fault& fault);

// How long an intermittent fault is active in each period: the remainders r < duty · period.
std::int64_t fault_on_ns_per_period(const hil::v1::Fault& fault);

// Empty, or what is wrong with the fault's window (a negative time, a duty outside (0, 1]).
std::string fault_window_error(const hil::v1::Fault& fault);

}  // namespace hil::transport
