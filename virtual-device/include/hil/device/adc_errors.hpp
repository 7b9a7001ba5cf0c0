// The ADC's static errors for one trial (offset, gain, reference, INL bow, DNL), folded into the
// comparator thresholds of the SAR ADC's analog half (docs/adc.md).
#pragma once

#include <cstdint>
#include <vector>

#include "hil/v1/frames.pb.h"

namespace hil::device {

// Rng stream of the ADC's draws (outside the sensor and chain streams).
inline constexpr std::uint64_t kAdcErrorStreamBase = 0x4144'4345'0000'0000ULL;  // "ADCE"

struct AdcErrorModel {
  hil::v1::AdcErrors record;
  std::vector<double> threshold_v;  // empty when every error is zero: the ideal thresholds
};

// Draws the trial's ADC errors from the profile's ranges; throws std::invalid_argument naming the field.
AdcErrorModel draw_adc_errors(const hil::v1::DeviceProfile& profile, std::uint64_t seed);

}  // namespace hil::device
