// The virtual device as a lockstep node. Per quantum it
//   1. applies what the firmware did in the previous quantum (DAC writes, ADC configuration, UART bytes),
//   2. steps the seven analog chains over the rig's truth on the analog grid,
//   3. clocks the Verilated SAR ADC through the timer-triggered scans of the quantum,
// and answers with the completed scans (the firmware's interrupts) and the bytes that went on the air.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "hil/device/adc_errors.hpp"
#include "hil/device/adc_waveform.hpp"
#include "hil/device/analog_chain.hpp"
#include "hil/device/device_faults.hpp"
#include "hil/device/radio_modem.hpp"
#include "hil/device/sar_adc.hpp"
#include "hil/device/sensor_model.hpp"
#include "hil/transport/node.hpp"

namespace hil::device {

// Checks a profile; throws std::invalid_argument naming the field.
void validate_profile(const hil::v1::DeviceProfile& profile);

class DeviceNode : public hil::transport::NodeHandler {
 public:
  // `context` makes the link on which the rig's sensor inputs arrive (the harness's context for inproc
  // runs); without one, the inputs must come inside each DeviceStep.
  explicit DeviceNode(hil::transport::Context* context = nullptr) : context_(context) {}
  hil::v1::Frame configure(const hil::v1::Configure& configure) override;
  hil::v1::Frame step(const hil::v1::Frame& frame) override;
  int64_t time_ns() const override { return time_ns_; }
  // The clone binds Fork.device_input_endpoint (its Ready names the bound one) and applies the Fork's
  // faults as Configure's would be.
  hil::v1::Frame forked(const hil::v1::Fork& fork, hil::transport::Context& context) override;

 private:
  // The sensor inputs of the step: inside it, or the next batch on the input link.
  const hil::v1::RigStateBatch& inputs_for(const hil::v1::DeviceStep& step);
  void apply_firmware(const hil::v1::FirmwareOutput& firmware, int64_t t_begin_ns, hil::v1::DeviceOutput& out);
  void step_analog(const hil::v1::RigStateBatch& rig);
  void run_adc(int64_t t_end_ns, hil::v1::DeviceOutput& out);
  // Clocks the ADC up to t_ns, driving its faults into it at each time they turn on or off.
  void run_adc_until(int64_t t_ns, const SarAdc::InputFn& input, std::vector<SarAdc::Scan>& completed);
  double input_voltage(unsigned mux_input, int64_t t_ns) const;
  void fill_counters(hil::v1::DeviceOutput& out) const;

  hil::transport::Context* context_;
  std::optional<hil::transport::Link> input_link_;
  hil::v1::Frame inputs_frame_;
  hil::v1::DeviceProfile profile_;
  std::vector<SensorModel> sensors_;            // in profile order: what each sensor senses
  std::vector<AnalogChain> chains_;             // in profile order
  std::vector<int> chain_of_mux_;               // mux input -> index in chains_
  // Before adc_, which reports to it: destroyed after it. Null unless DeviceConfig.waveform_trace asks.
  std::unique_ptr<AdcWaveform> waveform_;
  std::unique_ptr<SarAdc> adc_;
  std::optional<RadioModem> modem_;
  DeviceFaults faults_;                         // Configure.injected_faults of the device's kinds
  int64_t adc_faults_sampled_ns_ = -1;          // the ADC faults are driven as they were at this time
  bool adc_enabled_ = false;
  int64_t adc_period_ns_ = 0;
  int64_t next_trigger_ns_ = 0;
  // Analog output history on the grid history_t0_ns_ + i * step: the previous quantum's last point, then
  // this quantum's, so that sample-and-hold instants between grid points are interpolated.
  int64_t history_t0_ns_ = 0;
  std::vector<std::vector<double>> history_v_;  // [chain][i]
  bool analog_started_ = false;
  double unit_temperature_c_ = 25.0;            // thermal model state
  double thermal_step_fraction_ = 1.0;          // 1 - exp(-step / time constant)
  std::vector<double> unit_temperature_batch_;  // per sample of the current batch
  int64_t time_ns_ = 0;
  uint64_t adc_scans_ = 0, adc_overruns_ = 0, dac_writes_ = 0, analog_steps_ = 0;
};

}  // namespace hil::device
