// The shape of a RigStateBatch, checked by whoever reads one (the device, the harness) before it indexes
// the arrays: a rig of one's own may send anything.
#pragma once

#include <string>

#include "hil/v1/frames.pb.h"

namespace hil::transport {

// What is wrong with the batch's arrays, or "" when they hold what its counts say (docs/protocol.md,
// RigStateBatch): per sample of its grid t_first_ns + i·sample_period_ns, i < sample_count, 3 numbers of
// angular_velocity_rad_s and specific_force_m_s2, 1 of temperature_c, and 3 or none of
// angular_acceleration_rad_s2; per pose of pose_t_first_ns + j·pose_sample_period_ns, j <
// pose_sample_count, 3 of position_m and 4 of orientation_wxyz, the first and last pose on the sample grid;
// rest_specific_force_m_s2 3 or none. Names the field, what it holds and what it should.
std::string rig_batch_shape_problem(const hil::v1::RigStateBatch& batch);

}  // namespace hil::transport
