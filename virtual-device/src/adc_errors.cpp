#include "hil/device/adc_errors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "hil/device/rng.hpp"

namespace hil::device {

AdcErrorModel draw_adc_errors(const hil::v1::DeviceProfile& p, std::uint64_t seed) {
  for (const auto& [value, field] : {std::pair{p.adc_offset_range_lsb(), "adc.offset_range_lsb"},
                                     std::pair{p.adc_gain_error_range(), "adc.gain_error_range"},
                                     std::pair{p.adc_reference_error_range(), "adc.reference_error_range"},
                                     std::pair{p.adc_inl_bow_range_lsb(), "adc.inl_bow_range_lsb"},
                                     std::pair{p.adc_dnl_rms_lsb(), "adc.dnl_rms_lsb"}}) {
    if (!(value >= 0.0) || !std::isfinite(value)) throw std::invalid_argument(std::string(field) + ": must be >= 0");
  }
  constexpr int kCodes = 4096;
  AdcErrorModel model;
  Rng rng = Rng::for_stream(seed, kAdcErrorStreamBase);
  auto draw = [&rng](double range) { return range * (2.0 * rng.uniform() - 1.0); };
  auto& r = model.record;
  r.set_offset_lsb(draw(p.adc_offset_range_lsb()));
  r.set_gain_error(draw(p.adc_gain_error_range()));
  r.set_reference_error(draw(p.adc_reference_error_range()));
  r.set_inl_bow_lsb(draw(p.adc_inl_bow_range_lsb()));
  r.set_rng_stream(kAdcErrorStreamBase);
  const bool ideal = r.offset_lsb() == 0 && r.gain_error() == 0 && r.reference_error() == 0 && r.inl_bow_lsb() == 0 &&
                     p.adc_dnl_rms_lsb() == 0;
  if (ideal) return model;

  // Each threshold moves on its own by sigma = dnl_rms / sqrt(2), so that code widths (differences of
  // two thresholds) have the RMS error dnl_rms while the INL stays bounded, as in a real converter,
  // instead of growing like a random walk.
  std::vector<double> threshold_error_lsb(kCodes, 0.0);
  for (int k = 1; k < kCodes; ++k) threshold_error_lsb[k] = p.adc_dnl_rms_lsb() / std::sqrt(2.0) * rng.normal();

  const double lsb_v = p.adc_reference_v() / kCodes;
  const double slope_v = lsb_v * (1.0 + r.reference_error()) * (1.0 + r.gain_error());
  model.threshold_v.resize(kCodes);
  for (int k = 0; k < kCodes; ++k) {
    const double u = static_cast<double>(k) / (kCodes - 1);
    const double inl_lsb = r.inl_bow_lsb() * 4.0 * u * (1.0 - u) + threshold_error_lsb[k];
    model.threshold_v[k] = r.offset_lsb() * lsb_v + k * slope_v + inl_lsb * lsb_v;
  }
  // The resulting INL (against the transfer's own end-point line) and DNL, in LSB of that line.
  const double first = model.threshold_v[1], last = model.threshold_v[kCodes - 1];
  const double step = (last - first) / (kCodes - 2);
  double max_inl = 0, max_dnl = 0;
  for (int k = 1; k < kCodes; ++k) {
    max_inl = std::max(max_inl, std::abs((model.threshold_v[k] - (first + (k - 1) * step)) / step));
    if (k > 1) max_dnl = std::max(max_dnl, std::abs((model.threshold_v[k] - model.threshold_v[k - 1]) / step - 1.0));
  }
  r.set_max_abs_inl_lsb(max_inl);
  r.set_max_abs_dnl_lsb(max_dnl);
  return model;
}

}  // namespace hil::device
