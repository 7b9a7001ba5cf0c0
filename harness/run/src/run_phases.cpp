#include "hil/run/run_phases.hpp"

#include <sys/resource.h>

namespace hil::harness {

double cpu_seconds_of(int who) {
  rusage u{};
  if (::getrusage(who, &u) != 0) return 0.0;
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double process_cpu_s() { return cpu_seconds_of(RUSAGE_SELF) + cpu_seconds_of(RUSAGE_CHILDREN); }

void report_phases(const RunPhases& phases, int64_t device_time_ns, RunPhases::Clock::time_point now,
                   nlohmann::json& summary) {
  auto seconds = [](RunPhases::Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  const double loop_s = seconds(phases.loop_end - phases.start);
  const double total_s = seconds(now - phases.start);
  const double rest_s = total_s - loop_s - phases.reconstruction_s - phases.pose_outputs_s;
  summary["phases"] = {{"loop_s", loop_s},
                       {"reconstruction_s", phases.reconstruction_s},
                       {"pose_outputs_s", phases.pose_outputs_s},
                       {"other_analysis_and_outputs_s", rest_s > 0 ? rest_s : 0.0},
                       {"total_s", total_s},
                       {"loop_cpu_s", phases.loop_cpu_s},
                       {"total_cpu_s", process_cpu_s() - phases.cpu_start_s}};
  summary["run_wall_time_s"] = total_s;
  summary["run_realtime_factor"] = total_s > 0 ? phases.device_s(device_time_ns) / total_s : 0.0;
}

}  // namespace hil::harness
