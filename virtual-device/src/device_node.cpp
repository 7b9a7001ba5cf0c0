#include "hil/device/device_node.hpp"
#include "hil/transport/rig_batch.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace hil::device {

void validate_profile(const hil::v1::DeviceProfile& p) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(p.channels_size() == 7, "channels: the device has 7 analog chains, the profile has " +
                                      std::to_string(p.channels_size()));
  require(p.analog_step_ns() > 0 && p.analog_step_ns() <= 100'000, "analog_step_ns: must be in (0, 100000] (>= 10 kHz)");
  require(p.adc_reference_v() > 0, "adc.reference_v: must be > 0");
  require(p.adc_clock_hz() > 0, "adc.clock_hz: must be > 0");
  require(p.adc_bits() == 12, "adc.bits: the RTL converts 12 bits");
  require(p.uart_baud() > 0, "uart_baud: must be > 0");
  require(p.radio_bit_rate_bps() > 0, "radio.bit_rate_bps: must be > 0");
  require(p.modem_buffer_bytes() > 0, "radio.modem_buffer_bytes: must be > 0");
  require(p.thermal_time_constant_s() >= 0, "thermal.time_constant_s: must be >= 0");
  require(std::isfinite(p.self_heating_c()), "thermal.self_heating_c: must be finite");
  std::set<uint32_t> mux;
  for (const auto& c : p.channels()) {
    require(c.mux_input() < 7, "channels." + c.name() + ".mux_input: must be 0..6");
    require(mux.insert(c.mux_input()).second, "channels." + c.name() + ".mux_input: used twice");
    require(c.dac_channel() < 3, "channels." + c.name() + ".dac_channel: must be -1..2");
    // The chain's own checks (its transfer, the filter's band against the step rate): refused when the
    // profile is loaded, not when the device node builds the chain mid-run.
    AnalogChain check(c, p, 0);
  }
}

hil::v1::Frame DeviceNode::configure(const hil::v1::Configure& configure) {
  if (!configure.has_device()) throw std::invalid_argument("device node: Configure carries no DeviceConfig");
  profile_ = configure.device().profile();
  validate_profile(profile_);
  const uint64_t seed = configure.device().seed();
  chains_.clear();
  sensors_.clear();
  chain_of_mux_.assign(7, -1);
  for (int i = 0; i < profile_.channels_size(); ++i) {
    sensors_.emplace_back(profile_.channels(i), seed);
    chains_.emplace_back(profile_.channels(i), profile_, seed);
    chain_of_mux_[profile_.channels(i).mux_input()] = i;
  }
  SarAdc::Params adc_params;
  adc_params.clock_hz = profile_.adc_clock_hz();
  adc_params.reference_v = profile_.adc_reference_v();
  adc_params.channels = 7;
  AdcErrorModel adc_errors = draw_adc_errors(profile_, seed);
  adc_params.threshold_v = std::move(adc_errors.threshold_v);
  adc_params.threshold_offset_v = adc_errors.record.offset_lsb() * profile_.adc_reference_v() / 4096.0;
  adc_params.aperture_delay_ns = static_cast<int64_t>(std::llround(profile_.adc_aperture_delay_ns()));
  adc_params.aperture_jitter_rms_ns = profile_.adc_aperture_jitter_rms_ns();
  adc_params.jitter_seed = seed;
  adc_.reset();
  waveform_.reset();
  // One executable for traced and untraced runs (and the same code in-process for inproc runs): the traced
  // model is a separate library that only draws, driven beside the untraced one, so an untraced run pays a
  // null-pointer test per ADC clock and its codes come from the same model either way.
  if (configure.device().has_waveform_trace()) {
    const auto& trace = configure.device().waveform_trace();
    waveform_ = std::make_unique<AdcWaveform>(trace.fst_file(), trace.t_begin_ns(), trace.t_end_ns());
    adc_params.observer = waveform_.get();
  }
  adc_ = std::make_unique<SarAdc>(adc_params);
  modem_.emplace(profile_.uart_baud(), profile_.radio_bit_rate_bps(), profile_.modem_buffer_bytes());
  history_v_.assign(chains_.size(), {});
  analog_started_ = false;
  // Exact step of the first-order thermal lag on the analog grid.
  const double step_s = static_cast<double>(profile_.analog_step_ns()) * 1e-9;
  thermal_step_fraction_ =
      profile_.thermal_time_constant_s() > 0 ? -std::expm1(-step_s / profile_.thermal_time_constant_s()) : 1.0;
  adc_enabled_ = false;
  time_ns_ = 0;
  adc_scans_ = adc_overruns_ = dac_writes_ = analog_steps_ = 0;
  hil::v1::Frame ready;
  ready.mutable_ready();
  for (const auto& sensor : sensors_) *ready.mutable_ready()->add_sensor_errors() = sensor.errors();
  for (const auto& chain : chains_) *ready.mutable_ready()->add_chain_errors() = chain.chain_errors();
  *ready.mutable_ready()->mutable_adc_errors() = adc_errors.record;
  faults_ = DeviceFaults(configure.injected_faults(), profile_, ready.mutable_ready()->mutable_rejected_faults());
  adc_faults_sampled_ns_ = -1;
  input_link_.reset();
  if (!configure.device().input_bind_endpoint().empty()) {
    if (context_ == nullptr) throw std::logic_error("device node: an input endpoint needs a transport context");
    input_link_.emplace(hil::transport::Link::bind(*context_, configure.device().input_bind_endpoint()));
    ready.mutable_ready()->set_input_endpoint(input_link_->endpoint());
  }
  return ready;
}

hil::v1::Frame DeviceNode::forked(const hil::v1::Fork& fork, hil::transport::Context& context) {
  // The trace file is the parent's, and a traced run is looked at, not repeated.
  if (waveform_) throw std::invalid_argument("device node: a run with a waveform trace cannot fork");
  hil::v1::Frame ready;
  ready.mutable_ready();
  if (input_link_) {
    if (fork.device_input_endpoint().empty()) throw std::invalid_argument("device node: Fork carries no device_input_endpoint");
    input_link_->abandon_after_fork();
    input_link_.emplace(hil::transport::Link::bind(context, fork.device_input_endpoint()));
    ready.mutable_ready()->set_input_endpoint(input_link_->endpoint());
  }
  faults_ = DeviceFaults(fork.injected_faults(), profile_, ready.mutable_ready()->mutable_rejected_faults());
  adc_faults_sampled_ns_ = -1;
  return ready;
}

void DeviceNode::apply_firmware(const hil::v1::FirmwareOutput& firmware, int64_t t_begin_ns,
                                hil::v1::DeviceOutput& out) {
  for (const auto& write : firmware.dac()) {
    ++dac_writes_;
    // The 8-bit DAC moves the amplifier reference of the chains it trims: code 128 is no trim.
    const double trim_v = (static_cast<double>(write.code()) - 128.0) * profile_.dac_trim_span_v() / 256.0;
    for (size_t i = 0; i < chains_.size(); ++i) {
      if (profile_.channels(static_cast<int>(i)).dac_channel() == static_cast<int32_t>(write.channel())) {
        chains_[i].set_dac_trim_v(trim_v);
      }
    }
  }
  for (const auto& config : firmware.adc_config()) {
    adc_enabled_ = config.enabled();
    if (!adc_enabled_) continue;
    if (config.scan_period_ns() <= 0) throw std::invalid_argument("AdcConfig.scan_period_ns: must be > 0");
    adc_period_ns_ = config.scan_period_ns();
    // The timer's first update event is one period after it was started; a configuration that reaches
    // the device late (one quantum) keeps the timer's phase.
    next_trigger_ns_ = config.t_ns() + adc_period_ns_;
    if (next_trigger_ns_ < t_begin_ns) {
      next_trigger_ns_ += (t_begin_ns - next_trigger_ns_ + adc_period_ns_ - 1) / adc_period_ns_ * adc_period_ns_;
    }
  }
  for (const auto& chunk : firmware.uart()) modem_->on_uart(chunk, *out.mutable_radio());
}

void DeviceNode::step_analog(const hil::v1::RigStateBatch& rig) {
  const int64_t step_ns = profile_.analog_step_ns();
  if (const std::string problem = hil::transport::rig_batch_shape_problem(rig); !problem.empty()) {
    throw std::invalid_argument("device node: the rig's inputs are malformed: " + problem);
  }
  if (rig.sample_count() == 0) return;
  if (rig.sample_period_ns() != step_ns) {
    throw std::invalid_argument("RigStateBatch.sample_period_ns: " + std::to_string(rig.sample_period_ns()) +
                                " differs from the profile's analog_step_ns " + std::to_string(step_ns));
  }
  // The unit's temperature on this batch's grid (it lags the ambient; all chains share it).
  unit_temperature_batch_.resize(rig.sample_count());
  for (uint32_t i = 0; i < rig.sample_count(); ++i) {
    const double target_c = rig.temperature_c(static_cast<int>(i)) + profile_.self_heating_c();
    if (!analog_started_ && i == 0) {
      unit_temperature_c_ = target_c;  // powered up at its steady temperature
    } else {
      unit_temperature_c_ += (target_c - unit_temperature_c_) * thermal_step_fraction_;
    }
    unit_temperature_batch_[i] = unit_temperature_c_;
  }
  const bool have_alpha = rig.angular_acceleration_rad_s2_size() == 3 * static_cast<int>(rig.sample_count());
  // What channel c's sensor puts out for a motion (f, ω, α) at the unit's temperature t_c.
  const auto sensed = [this](size_t c, const Eigen::Vector3d& f, const Eigen::Vector3d& w, const Eigen::Vector3d* alpha,
                             double t_c) {
    const auto& sensor = sensors_[c];
    chains_[c].set_sensor_offset_unit(sensor.offset(t_c));
    switch (profile_.channels(static_cast<int>(c)).kind()) {
      case hil::v1::CHANNEL_KIND_GYROSCOPE: return sensor.sensed(w, t_c);
      case hil::v1::CHANNEL_KIND_ACCELEROMETER: {
        if (!sensor.has_lever_arm()) return sensor.sensed(f, t_c);
        if (alpha == nullptr) throw std::invalid_argument("device node: the rig's inputs lack the angular acceleration the lever arms need");
        return sensor.sensed(sensor.at_position(f, w, *alpha), t_c);
      }
      default: return sensor.sensed(Eigen::Vector3d::Zero(), t_c);
    }
  };
  const auto input_of = [this, &rig, have_alpha, &sensed](size_t c, uint32_t i) {
    const int k = static_cast<int>(3 * i);
    const auto vec = [k](const google::protobuf::RepeatedField<double>& v) { return Eigen::Vector3d(v[k], v[k + 1], v[k + 2]); };
    const Eigen::Vector3d alpha = have_alpha ? vec(rig.angular_acceleration_rad_s2()) : Eigen::Vector3d::Zero();
    return sensed(c, vec(rig.specific_force_m_s2()), vec(rig.angular_velocity_rad_s()), have_alpha ? &alpha : nullptr,
                  unit_temperature_batch_[i]);
  };
  // Powered up still: at the rest inputs the rig gives for the instant before t = 0, if it gives them.
  const bool have_rest = rig.rest_specific_force_m_s2_size() == 3;
  const auto rest_input_of = [this, &rig, &sensed](size_t c) {
    const auto& r = rig.rest_specific_force_m_s2();
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    return sensed(c, Eigen::Vector3d(r[0], r[1], r[2]), zero, &zero, unit_temperature_batch_[0]);
  };
  uint32_t first = 0;
  for (size_t c = 0; c < chains_.size(); ++c) {
    auto& history = history_v_[c];
    if (!analog_started_) {
      history.clear();
      if (have_rest) {
        const double rest = rest_input_of(c);
        chains_[c].reset_at_rest(rest, input_of(c, 0));
      } else {
        chains_[c].reset_steady(input_of(c, 0));
      }
      history.push_back(chains_[c].output_v());
    } else {
      history.erase(history.begin(), history.end() - 1);  // keep the previous quantum's last point
    }
  }
  if (!analog_started_) {
    history_t0_ns_ = rig.t_first_ns();
    first = 1;
    analog_started_ = true;
  } else {
    history_t0_ns_ = rig.t_first_ns() - step_ns;
  }
  for (size_t c = 0; c < chains_.size(); ++c) {
    auto& history = history_v_[c];
    const bool faulted = faults_.acts_on_chain(c);
    if (!faulted && !waveform_) {
      for (uint32_t i = first; i < rig.sample_count(); ++i) history.push_back(chains_[c].step(input_of(c, i)));
      continue;
    }
    for (uint32_t i = first; i < rig.sample_count(); ++i) {
      const double input = input_of(c, i);
      const int64_t t_ns = rig.t_first_ns() + static_cast<int64_t>(i) * step_ns;
      history.push_back(faulted ? chains_[c].step(input, faults_.chain_effects(c, t_ns, chains_[c])) : chains_[c].step(input));
      if (waveform_) {
        waveform_->analog_point(profile_.channels(static_cast<int>(c)).mux_input(), t_ns,
                                {chains_[c].last_sensor_v(), chains_[c].last_amplifier_v(), history.back()});
      }
    }
  }
  analog_steps_ += rig.sample_count() - first;
}

double DeviceNode::input_voltage(unsigned mux_input, int64_t t_ns) const {
  const auto& history = history_v_[static_cast<size_t>(chain_of_mux_[mux_input])];
  const int64_t step_ns = profile_.analog_step_ns();
  const int64_t offset_ns = std::max<int64_t>(0, t_ns - history_t0_ns_);
  const size_t index = static_cast<size_t>(offset_ns / step_ns);
  if (index + 1 >= history.size()) return history.back();
  const double fraction = static_cast<double>(offset_ns - static_cast<int64_t>(index) * step_ns) / static_cast<double>(step_ns);
  return history[index] + fraction * (history[index + 1] - history[index]);
}

void DeviceNode::run_adc(int64_t t_end_ns, hil::v1::DeviceOutput& out) {
  std::vector<SarAdc::Scan> completed;
  const SarAdc::InputFn input = [this](unsigned mux_input, int64_t t_ns) { return input_voltage(mux_input, t_ns); };
  if (adc_enabled_) {
    for (; next_trigger_ns_ <= t_end_ns; next_trigger_ns_ += adc_period_ns_) {
      run_adc_until(next_trigger_ns_, input, completed);
      adc_->trigger(next_trigger_ns_);
    }
  }
  run_adc_until(t_end_ns, input, completed);
  if (waveform_) waveform_->advance_to(t_end_ns);
  for (const auto& scan : completed) {
    auto* s = out.add_scans();
    s->set_trigger_t_ns(scan.trigger_t_ns);
    s->set_done_t_ns(scan.done_t_ns);
    for (uint16_t code : scan.codes) s->add_codes(code);
    s->set_overrun(scan.overrun);
    ++adc_scans_;
    if (scan.overrun) ++adc_overruns_;
  }
}

void DeviceNode::run_adc_until(int64_t t_ns, const SarAdc::InputFn& input, std::vector<SarAdc::Scan>& completed) {
  if (faults_.has_adc_faults()) {
    // Each clock edge at time e sees the faults as they are at e: drive a change at c after the edges
    // before c and before the first edge at or after it.
    for (int64_t change_ns = faults_.next_adc_change_ns(adc_faults_sampled_ns_); change_ns <= t_ns;
         change_ns = faults_.next_adc_change_ns(adc_faults_sampled_ns_)) {
      adc_->run_until(change_ns - 1, input, completed);
      adc_->set_faults(faults_.adc_faults_at(change_ns, *adc_));
      adc_faults_sampled_ns_ = change_ns;
    }
  }
  adc_->run_until(t_ns, input, completed);
}

void DeviceNode::fill_counters(hil::v1::DeviceOutput& out) const {
  auto* c = out.mutable_counters();
  c->set_adc_scans(adc_scans_);
  c->set_adc_overruns(adc_overruns_);
  c->set_adc_clock_cycles(adc_->clock_cycles());
  c->set_uart_bytes_in(modem_->bytes_in());
  c->set_radio_bytes_out(modem_->bytes_out());
  c->set_modem_overflow_bytes(modem_->overflow_bytes());
  c->set_modem_bytes_queued(modem_->queued_at(time_ns_));
  c->set_downlink_bytes_in(modem_->downlink_bytes_in());
  c->set_downlink_bytes_out(modem_->downlink_bytes_out());
  c->set_dac_writes(dac_writes_);
  c->set_analog_steps(analog_steps_);
  uint64_t saturated = 0;
  for (const auto& chain : chains_) {
    saturated += chain.saturated_steps();
    c->add_saturated_by_channel(chain.saturated_steps());
    c->add_over_range_by_channel(chain.over_range_steps());
  }
  c->set_saturated_samples(saturated);
  c->set_unit_temperature_c(unit_temperature_c_);
}

const hil::v1::RigStateBatch& DeviceNode::inputs_for(const hil::v1::DeviceStep& step) {
  if (!input_link_ || step.rig().sample_count() > 0) return step.rig();
  // For as long as the harness lives: a rig that died is the harness's to report.
  hil::v1::Frame frame = hil::transport::await_frame(*input_link_);
  if (!frame.has_rig_state()) throw std::invalid_argument("device node: expected the rig's inputs on the input link");
  inputs_frame_ = std::move(frame);
  const auto& inputs = inputs_frame_.rig_state();
  const int64_t last_ns = inputs.t_first_ns() + (static_cast<int64_t>(inputs.sample_count()) - 1) * inputs.sample_period_ns();
  if (inputs.sample_count() > 0 && last_ns > step.t_end_ns()) {
    throw std::invalid_argument("device node: the rig's inputs end at " + std::to_string(last_ns) +
                                " ns, after the step's end " + std::to_string(step.t_end_ns()) + " ns");
  }
  return inputs;
}

hil::v1::Frame DeviceNode::step(const hil::v1::Frame& frame) {
  if (!adc_) throw std::logic_error("device node: step before Configure");
  hil::v1::Frame reply;
  auto* out = reply.mutable_device_output();
  if (frame.has_drain()) {
    // After the last quantum: the firmware's last bytes go through the modem and onto the air.
    apply_firmware(frame.drain().firmware(), frame.drain().t_ns(), *out);
    if (waveform_) waveform_->close();  // the file is complete when the harness has the answer
    time_ns_ = frame.drain().t_ns();
    out->set_t_end_ns(time_ns_);
    fill_counters(*out);
    return reply;
  }
  if (!frame.has_device_step()) throw std::invalid_argument("device node: expected DeviceStep or Drain");
  const auto& step = frame.device_step();
  apply_firmware(step.firmware(), step.t_begin_ns(), *out);
  for (const auto& chunk : step.downlink()) modem_->on_air(chunk, *out->mutable_uart_rx());
  step_analog(inputs_for(step));
  run_adc(step.t_end_ns(), *out);
  faults_.take_records(*out->mutable_faults_applied());
  time_ns_ = step.t_end_ns();
  out->set_t_end_ns(time_ns_);
  fill_counters(*out);
  return reply;
}

}  // namespace hil::device
