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
  source_ = make_truth_source(config_);
  oven_.reset();
  if (config_.oven().stages_size() > 0) {
    OvenOptions options;
    options.initial_c = config_.oven().initial_c();
    for (const auto& stage : config_.oven().stages()) {
      OvenStage s;
      s.kind = stage.step() ? OvenStage::Kind::step : OvenStage::Kind::ramp;
      s.target_c = stage.target_c();
      s.rate_c_per_s = stage.rate_c_per_s();
      s.hold_s = stage.hold_s();
      options.stages.push_back(s);
    }
    oven_.emplace(options);
  }
  device_link_.reset();
  if (!config_.device_input_endpoint().empty()) {
    if (context_ == nullptr) throw std::logic_error("rig node: a device input endpoint needs a transport context");
    device_link_.emplace(hil::transport::Link::connect(*context_, config_.device_input_endpoint()));
  }
  capture_.reset();
  capture_file_ = config_.record_frames_file();
  if (!capture_file_.empty()) {
    capture_.emplace(capture_file_, std::ios::binary | std::ios::trunc);
    if (!*capture_) throw std::runtime_error("rig: cannot write the frame capture " + capture_file_);
  }
  next_sample_ns_ = 0;
  time_ns_ = 0;
  hil::v1::Frame ready;
  ready.mutable_ready();
  return ready;
}

hil::v1::Frame RigNode::forked(const hil::v1::Fork& fork, hil::transport::Context& context) {
  if (device_link_) {
    if (fork.device_input_endpoint().empty()) throw std::invalid_argument("rig node: Fork carries no device_input_endpoint");
    device_link_->abandon_after_fork();
    device_link_.emplace(hil::transport::Link::connect(context, fork.device_input_endpoint()));
  }
  // The parent's capture stays its own (each frame was flushed: nothing is pending); the clone appends
  // to the copy the harness made.
  capture_.reset();
  capture_file_ = fork.record_frames_file();
  if (!capture_file_.empty()) {
    capture_.emplace(capture_file_, std::ios::binary | std::ios::app);
    if (!*capture_) throw std::runtime_error("rig: cannot append to the frame capture " + capture_file_);
  }
  hil::v1::Frame ready;
  ready.mutable_ready();
  return ready;
}

hil::v1::Frame RigNode::step(const hil::v1::Frame& frame) {
  if (!frame.has_rig_step()) throw std::invalid_argument("rig node: expected RigStep");
  if (!source_) throw std::logic_error("rig node: step before Configure");
  const int64_t t_end_ns = frame.rig_step().t_end_ns();
  const int64_t period_ns = config_.sample_period_ns();
  const int64_t count = next_sample_ns_ <= t_end_ns ? (t_end_ns - next_sample_ns_) / period_ns + 1 : 0;
  if (count > 0) source_->prepare(next_sample_ns_ + (count - 1) * period_ns);
  // The first pose sample of this batch: the first multiple of the pose period at or after t_first.
  const int64_t pose_first_ns = (next_sample_ns_ + pose_period_ns_ - 1) / pose_period_ns_ * pose_period_ns_;

  hil::v1::Frame inputs_frame, truth_frame;
  auto* inputs = inputs_frame.mutable_rig_state();  // sensor inputs on the analog grid
  auto* truth = device_link_ ? truth_frame.mutable_rig_state() : inputs;  // truth-only fields on the pose grid
  inputs->set_t_first_ns(next_sample_ns_);
  inputs->set_sample_period_ns(period_ns);
  inputs->set_sample_count(static_cast<uint32_t>(count));
  truth->set_pose_t_first_ns(pose_first_ns);
  truth->set_pose_sample_period_ns(pose_period_ns_);
  if (device_link_) {
    // The harness's copy holds the sensor inputs at the pose instants only.
    truth->set_t_first_ns(pose_first_ns);
    truth->set_sample_period_ns(pose_period_ns_);
  }
  if (next_sample_ns_ == 0 && count > 0) {
    // Before the law starts the device is still at the start pose: f = Rᵀ·(0, 0, g).
    const Eigen::Vector3d rest = source_->at(0).orientation.conjugate() * Eigen::Vector3d(0, 0, config_.gravity_m_s2());
    for (int j = 0; j < 3; ++j) inputs->add_rest_specific_force_m_s2(rest[j]);
  }
  auto* rate = inputs->mutable_angular_velocity_rad_s();
  auto* force = inputs->mutable_specific_force_m_s2();
  auto* angular_acceleration = inputs->mutable_angular_acceleration_rad_s2();
  auto* temperature = inputs->mutable_temperature_c();
  angular_acceleration->Reserve(static_cast<int>(3 * count));
  rate->Reserve(static_cast<int>(3 * count));
  force->Reserve(static_cast<int>(3 * count));
  temperature->Reserve(static_cast<int>(count));
  uint32_t pose_count = 0;
  for (int64_t i = 0; i < count; ++i) {
    const int64_t t_ns = next_sample_ns_ + i * period_ns;
    const Kinematics k = source_->at(t_ns);
    const double ambient_c = oven_ ? oven_->at(static_cast<double>(t_ns) * 1e-9).temperature_c : config_.temperature_c();
    for (int j = 0; j < 3; ++j) {
      rate->AddAlreadyReserved(k.angular_velocity_rad_s[j]);
      force->AddAlreadyReserved(k.specific_force_m_s2[j]);
      angular_acceleration->AddAlreadyReserved(k.angular_acceleration_rad_s2[j]);
    }
    temperature->AddAlreadyReserved(ambient_c);
    if (t_ns % pose_period_ns_ != 0) continue;
    ++pose_count;
    for (int j = 0; j < 3; ++j) truth->add_position_m(k.position_m[j]);
    truth->add_orientation_wxyz(k.orientation.w());
    truth->add_orientation_wxyz(k.orientation.x());
    truth->add_orientation_wxyz(k.orientation.y());
    truth->add_orientation_wxyz(k.orientation.z());
    if (device_link_) {
      for (int j = 0; j < 3; ++j) {
        truth->add_angular_velocity_rad_s(k.angular_velocity_rad_s[j]);
        truth->add_specific_force_m_s2(k.specific_force_m_s2[j]);
        truth->add_angular_acceleration_rad_s2(k.angular_acceleration_rad_s2[j]);
      }
      truth->add_temperature_c(ambient_c);
    }
  }
  truth->set_pose_sample_count(pose_count);
  next_sample_ns_ += count * period_ns;
  time_ns_ = t_end_ns;
  if (!device_link_) {
    capture(CaptureDestination::harness, inputs_frame);
    return inputs_frame;
  }
  truth->set_sample_count(pose_count);
  capture(CaptureDestination::device, inputs_frame);
  device_link_->send(inputs_frame);
  capture(CaptureDestination::harness, truth_frame);
  return truth_frame;
}

void RigNode::capture(CaptureDestination destination, const hil::v1::Frame& frame) {
  if (!capture_) return;
  const std::string bytes = frame.SerializeAsString();
  const auto n = static_cast<uint32_t>(bytes.size());
  const char header[5] = {static_cast<char>(n & 0xFF), static_cast<char>((n >> 8) & 0xFF),
                          static_cast<char>((n >> 16) & 0xFF), static_cast<char>(n >> 24),
                          static_cast<char>(destination)};
  capture_->write(header, sizeof header);
  capture_->write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  capture_->flush();  // a run that fails later keeps every frame up to then
  if (!*capture_) throw std::runtime_error("rig: writing the frame capture " + capture_file_ + " failed (disk full?)");
}

}  // namespace hil::rig
