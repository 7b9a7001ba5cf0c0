// The faults the device node applies (docs/fault-injection.md, "Device"): the sensor, analog-chain, ADC
// and thermal kinds of Configure.injected_faults, checked against the profile, scheduled on the analog grid
// (chains) and the ADC clock (converter), composed into the effects each model applies, and confirmed.
// Kinds that other nodes own are not the device's and are left to them.
#pragma once

#include <cstdint>
#include <vector>

#include "google/protobuf/repeated_field.h"
#include "hil/device/analog_chain.hpp"
#include "hil/device/fault_schedule.hpp"
#include "hil/device/rng.hpp"
#include "hil/device/sar_adc.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::device {

// Rng stream of a noise burst's draws, from the fault's own draw_seed.
inline constexpr std::uint64_t kFaultNoiseStream = 0x4641'554C'5400'0000ULL;  // "FAULT"

// Whether the device node applies faults of this kind.
bool is_device_fault_kind(hil::v1::Fault::Kind kind);

class DeviceFaults {
 public:
  DeviceFaults() = default;  // no faults
  // Keeps the device's faults of `faults`; one whose target the profile does not have (or whose window or
  // parameter is malformed) is answered in `rejected` and not applied.
  DeviceFaults(const google::protobuf::RepeatedPtrField<hil::v1::Fault>& faults, const hil::v1::DeviceProfile& profile,
               google::protobuf::RepeatedPtrField<hil::v1::FaultRejected>* rejected);

  // Whether any fault acts on chain c (in profile order): only those chains take the faulted step.
  bool acts_on_chain(size_t c) const { return c < chain_faults_.size() && !chain_faults_[c].empty(); }
  // Samples chain c's faults at grid point t_ns, before `chain` steps to it; confirms those that take
  // effect there (reading the chain's last values) and returns what they do.
  ChainFaultEffects chain_effects(size_t c, int64_t t_ns, const AnalogChain& chain);

  bool has_adc_faults() const { return !adc_faults_.empty(); }
  // The first time after t_ns at which an ADC fault may turn on or off; kNeverNs if none.
  int64_t next_adc_change_ns(int64_t t_ns) const;
  // Samples the ADC faults at t_ns (a clock edge of `adc`, or just before the first one at or after it)
  // and returns what the converter is to do from there; confirms those that take effect.
  SarAdc::Faults adc_faults_at(int64_t t_ns, const SarAdc& adc);

  // The records written since the last call, in time order.
  void take_records(google::protobuf::RepeatedPtrField<hil::v1::FaultApplied>& out);

 private:
  struct ChainFault {
    size_t index;             // in schedule_
    double held_sensor_v = 0; // stuck kinds: captured at the first activation
    Rng noise{Rng::for_stream(0, kFaultNoiseStream)};
  };
  void confirm_chain_fault(const ChainFault& cf, size_t c, int64_t t_ns, const AnalogChain& chain);
  void confirm_adc_fault(size_t index, int64_t t_ns, const SarAdc& adc);

  hil::v1::DeviceProfile profile_;
  FaultSchedule schedule_;
  std::vector<std::vector<ChainFault>> chain_faults_;  // [chain]
  std::vector<size_t> adc_faults_;                    // indices in schedule_
};

}  // namespace hil::device
