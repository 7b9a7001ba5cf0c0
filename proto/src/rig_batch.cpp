#include "hil/transport/rig_batch.hpp"

#include <cstdint>

namespace hil::transport {
namespace {

// "" when `field` holds `per` numbers per item of `count` (or none, when that is allowed).
std::string count_problem(const char* field, int size, int per, std::uint32_t count, const char* items, bool may_be_empty) {
  const long long expected = static_cast<long long>(per) * count;
  if (size == expected || (may_be_empty && size == 0)) return "";
  return std::string(field) + " holds " + std::to_string(size) + " numbers, " + std::to_string(per) + " per " + items +
         " of " + std::to_string(count) + " expected (" + std::to_string(expected) + ")";
}

}  // namespace

std::string rig_batch_shape_problem(const hil::v1::RigStateBatch& b) {
  const std::uint32_t n = b.sample_count(), m = b.pose_sample_count();
  if (n > 0 && b.sample_period_ns() <= 0) return "sample_period_ns must be > 0 with samples, got " + std::to_string(b.sample_period_ns());
  if (m > 0 && b.pose_sample_period_ns() <= 0) {
    return "pose_sample_period_ns must be > 0 with poses, got " + std::to_string(b.pose_sample_period_ns());
  }
  for (const std::string& problem :
       {count_problem("angular_velocity_rad_s", b.angular_velocity_rad_s_size(), 3, n, "sample", false),
        count_problem("specific_force_m_s2", b.specific_force_m_s2_size(), 3, n, "sample", false),
        count_problem("temperature_c", b.temperature_c_size(), 1, n, "sample", false),
        count_problem("angular_acceleration_rad_s2", b.angular_acceleration_rad_s2_size(), 3, n, "sample", true),
        count_problem("position_m", b.position_m_size(), 3, m, "pose", false),
        count_problem("orientation_wxyz", b.orientation_wxyz_size(), 4, m, "pose", false),
        count_problem("rest_specific_force_m_s2", b.rest_specific_force_m_s2_size(), 3, 1, "batch", true)}) {
    if (!problem.empty()) return problem;
  }
  // The reader of a pose looks its rates up on the sample grid, at (t - t_first_ns) / sample_period_ns:
  // the first and the last pose instants must be points of it, so that every lookup lies inside it.
  if (m == 0) return "";
  for (const std::uint32_t j : {0u, m - 1}) {
    const std::int64_t t = b.pose_t_first_ns() + static_cast<std::int64_t>(j) * b.pose_sample_period_ns();
    const std::int64_t offset = t - b.t_first_ns();
    if (n == 0 || offset < 0 || offset % b.sample_period_ns() != 0 || offset / b.sample_period_ns() >= n) {
      return "pose " + std::to_string(j) + " at " + std::to_string(t) + " ns is not a point of the sample grid (" +
             std::to_string(n) + " samples from " + std::to_string(b.t_first_ns()) + " ns every " +
             std::to_string(b.sample_period_ns()) + " ns)";
    }
  }
  return "";
}

}  // namespace hil::transport
