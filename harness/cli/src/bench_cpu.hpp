// CPU time as the benchmarks count it (hil-bench).
#pragma once

#include <sys/resource.h>

namespace hil::bench {

// User + system seconds of a getrusage() answer.
inline double cpu_seconds_of(const rusage& u) {
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// `who` (RUSAGE_SELF, or RUSAGE_CHILDREN: every descendant waited for, each level reaping the one below).
inline double cpu_seconds_of(int who) {
  rusage u{};
  getrusage(who, &u);
  return cpu_seconds_of(u);
}

}  // namespace hil::bench
