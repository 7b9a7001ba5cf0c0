// The rig as a lockstep node: answers RigStep with the truth on its sample grid.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>

#include "hil/rig/motion_law.hpp"
#include "hil/rig/oven.hpp"
#include "hil/rig/truth_source.hpp"
#include "hil/transport/node.hpp"

namespace hil::rig {

// With a device input endpoint in its configuration, each step sends the sensor inputs straight to the
// device (one hop) and answers the harness with the truth on the pose grid only.
class RigNode : public hil::transport::NodeHandler {
 public:
  // `context` makes the link to the device; it must be the harness's context for inproc runs.
  explicit RigNode(hil::transport::Context* context = nullptr) : context_(context) {}
  hil::v1::Frame configure(const hil::v1::Configure& configure) override;
  // Every grid point t with t <= t_end_ns not yet published (the first batch starts at t = 0).
  hil::v1::Frame step(const hil::v1::Frame& frame) override;
  int64_t time_ns() const override { return time_ns_; }
  // The clone's link to the device's clone (Fork.device_input_endpoint) and its frame capture.
  hil::v1::Frame forked(const hil::v1::Fork& fork, hil::transport::Context& context) override;

  // Where a captured frame went (docs/protocol.md, "The rig's frame capture").
  enum class CaptureDestination : uint8_t { device = 1, harness = 2 };

 private:
  // Appends one frame to the capture file when RigConfig.record_frames_file is set; throws
  // std::runtime_error naming the file when the write fails.
  void capture(CaptureDestination destination, const hil::v1::Frame& frame);
  std::optional<std::ofstream> capture_;
  std::string capture_file_;
  hil::transport::Context* context_;
  std::optional<hil::transport::Link> device_link_;
  hil::v1::RigConfig config_;
  std::unique_ptr<TruthSource> source_;  // the commanded law, or the servo's achieved motion
  std::optional<OvenProfile> oven_;  // the ambient, when the scenario drives one
  int64_t next_sample_ns_ = 0;
  int64_t pose_period_ns_ = 0;
  int64_t time_ns_ = 0;
};

}  // namespace hil::rig
