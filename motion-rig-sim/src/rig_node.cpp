#include "hil/rig/rig_node.hpp"

#include <stdexcept>

namespace hil::rig {

hil::v1::Frame RigNode::configure(const hil::v1::Configure& configure) {
  if (!configure.has_rig()) throw std::invalid_argument("rig node: Configure carries no RigConfig");
  config_ = configure.rig();
  if (config_.sample_period_ns() <= 0) throw std::invalid_argument("rig: sample_period_ns must be > 0");
  pose_period_ns_ = config_.pose_sample_period_ns() == 0 ? config_.sample_period_ns() : config_.pose_sample_period_ns();
  if (pose_period_ns_ < 0 || pose_period_ns_ % config_.sample_period_ns() != 0) {
    throw std::invalid_argument("rig: pose_sample_period_ns must be a multiple of sample_period_ns");
  }
  law_.emplace(config_.law(), config_.gravity_m_s2());
  next_sample_ns_ = 0;
  time_ns_ = 0;
  hil::v1::Frame ready;
  ready.mutable_ready();
  return ready;
}

hil::v1::Frame RigNode::step(const hil::v1::Frame& frame) {
  if (!frame.has_rig_step()) throw std::invalid_argument("rig node: expected RigStep");
  if (!law_) throw std::logic_error("rig node: step before Configure");
  const int64_t t_end_ns = frame.rig_step().t_end_ns();
  const int64_t period_ns = config_.sample_period_ns();

  hil::v1::Frame reply;
  auto* batch = reply.mutable_rig_state();
  batch->set_t_first_ns(next_sample_ns_);
  batch->set_sample_period_ns(period_ns);
  const int64_t count = next_sample_ns_ <= t_end_ns ? (t_end_ns - next_sample_ns_) / period_ns + 1 : 0;
  batch->set_sample_count(static_cast<uint32_t>(count));
  auto* position = batch->mutable_position_m();
  auto* orientation = batch->mutable_orientation_wxyz();
  auto* rate = batch->mutable_angular_velocity_rad_s();
  auto* angular_acceleration = batch->mutable_angular_acceleration_rad_s2();
  auto* force = batch->mutable_specific_force_m_s2();
  auto* temperature = batch->mutable_temperature_c();
  rate->Reserve(static_cast<int>(3 * count));
  force->Reserve(static_cast<int>(3 * count));
  temperature->Reserve(static_cast<int>(count));
  // The first pose sample of this batch: the first multiple of the pose period at or after t_first.
  const int64_t pose_first_ns = (next_sample_ns_ + pose_period_ns_ - 1) / pose_period_ns_ * pose_period_ns_;
  batch->set_pose_t_first_ns(pose_first_ns);
  batch->set_pose_sample_period_ns(pose_period_ns_);
  uint32_t pose_count = 0;
  for (int64_t i = 0; i < count; ++i) {
    const int64_t t_ns = next_sample_ns_ + i * period_ns;
    const Kinematics k = law_->at(static_cast<double>(t_ns) * 1e-9);
    for (int j = 0; j < 3; ++j) {
      rate->AddAlreadyReserved(k.angular_velocity_rad_s[j]);
      force->AddAlreadyReserved(k.specific_force_m_s2[j]);
    }
    temperature->AddAlreadyReserved(config_.temperature_c());
    if (t_ns % pose_period_ns_ != 0) continue;
    ++pose_count;
    for (int j = 0; j < 3; ++j) {
      position->Add(k.position_m[j]);
      angular_acceleration->Add(k.angular_acceleration_rad_s2[j]);
    }
    orientation->Add(k.orientation.w());
    orientation->Add(k.orientation.x());
    orientation->Add(k.orientation.y());
    orientation->Add(k.orientation.z());
  }
  batch->set_pose_sample_count(pose_count);
  next_sample_ns_ += count * period_ns;
  time_ns_ = t_end_ns;
  return reply;
}

}  // namespace hil::rig
