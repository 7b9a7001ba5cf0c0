#include "hil/radio/nvm_image.hpp"

#include <bit>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "hil/radio/decoder.hpp"

namespace hil::harness {

namespace {

constexpr double kThermalReferenceC = 25.0;  // the drift is referred to 25 °C (docs/device-profile.md)

// ∫ TD dT of the paper's eq. 6 in deg/s (the device model's own law, docs/device-profile.md).
double eq6_integral_deg_s(double t_c) { return t_c * t_c * (0.1 + t_c * (0.002 / 3.0 + t_c * 0.000003)); }

// The nominal offset drift of a gyro at temperature T, in its input unit (rad/s).
double nominal_drift_unit(const hil::v1::AnalogChannel& c, double t_c) {
  if (c.thermal_drift_law() == hil::v1::THERMAL_DRIFT_LAW_EQ6) {
    return (eq6_integral_deg_s(t_c) - eq6_integral_deg_s(kThermalReferenceC)) * std::numbers::pi / 180.0;
  }
  return c.thermal_drift_unit_per_c() * (t_c - kThermalReferenceC);
}

void put_u16(std::vector<std::uint8_t>& out, std::size_t at, std::uint16_t v) {
  out[at] = static_cast<std::uint8_t>(v & 0xFF);
  out[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::vector<std::uint8_t>& out, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
void put_f32(std::vector<std::uint8_t>& out, std::size_t at, float v) { put_u32(out, at, std::bit_cast<std::uint32_t>(v)); }

}  // namespace

NvmContents nvm_contents_from_profile(const hil::v1::DeviceProfile& profile, bool zero_offsets) {
  NvmContents n;
  const double lsb_v = profile.adc_reference_v() / std::pow(2.0, profile.adc_bits());
  const double mid_code = (std::pow(2.0, profile.adc_bits()) - 1.0) / 2.0;  // 2047.5: the output mid voltage
  std::array<const hil::v1::AnalogChannel*, 3> gyros{};
  for (const auto& c : profile.channels()) {
    const int axis = static_cast<int>(c.axis()) - 1;
    if (axis < 0 || axis > 2) continue;
    const double per_code_unit = lsb_v / profile.amplifier_gain() / c.sensitivity_v_per_unit();
    if (c.kind() == hil::v1::CHANNEL_KIND_ACCELEROMETER) {
      n.accelerometer_matrix[axis][axis] = static_cast<float>(per_code_unit);
      n.accelerometer_offset[axis] = static_cast<float>(-mid_code * per_code_unit);
    } else if (c.kind() == hil::v1::CHANNEL_KIND_GYROSCOPE) {
      const double per_code_deg_s = per_code_unit * 180.0 / std::numbers::pi;
      n.gyroscope_matrix[axis][axis] = static_cast<float>(per_code_deg_s);
      n.gyroscope_offset[axis] = static_cast<float>(-mid_code * per_code_deg_s);
      if (c.dac_channel() >= 0 && c.dac_channel() < 3) gyros[static_cast<std::size_t>(c.dac_channel())] = &c;
    }
  }
  for (std::size_t row = 0; row < kNvmTableRows; ++row) {
    NvmThermalRow r;
    r.temperature_c = static_cast<float>(-10.0 + 5.0 * static_cast<double>(row));
    for (std::size_t g = 0; g < 3; ++g) {
      if (zero_offsets || gyros[g] == nullptr) continue;
      r.gyro_offset_v[g] = static_cast<float>(gyros[g]->sensitivity_v_per_unit() * nominal_drift_unit(*gyros[g], r.temperature_c));
    }
    n.thermal.push_back(r);
  }
  return n;
}

std::vector<std::uint8_t> serialise_nvm(const NvmContents& n) {
  if (n.thermal.empty() || n.thermal.size() > kNvmTableRows) {
    throw std::invalid_argument("NVM image: the thermal table needs 1 .. 16 rows, has " + std::to_string(n.thermal.size()));
  }
  std::vector<std::uint8_t> image(kNvmImageBytes, 0);
  image[0] = 'I';
  image[1] = 'M';
  image[2] = 'U';
  image[3] = 'C';
  put_u16(image, 4, 1);    // format version
  put_u16(image, 6, 356);  // payload length
  auto put_calibration = [&](std::size_t at, const auto& matrix, const auto& offset) {
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t c = 0; c < 3; ++c) put_f32(image, at + 4 * (3 * r + c), matrix[r][c]);
    }
    for (std::size_t i = 0; i < 3; ++i) put_f32(image, at + 36 + 4 * i, offset[i]);
  };
  put_calibration(8, n.accelerometer_matrix, n.accelerometer_offset);
  put_calibration(56, n.gyroscope_matrix, n.gyroscope_offset);
  image[104] = static_cast<std::uint8_t>(n.thermal.size());
  for (std::size_t row = 0; row < n.thermal.size(); ++row) {
    const std::size_t at = 108 + 16 * row;
    put_f32(image, at, n.thermal[row].temperature_c);
    for (std::size_t g = 0; g < 3; ++g) put_f32(image, at + 4 + 4 * g, n.thermal[row].gyro_offset_v[g]);
  }
  put_u32(image, 364, ~radio_crc32_update(kRadioCrc32Init, std::span<const std::uint8_t>(image.data(), 364)));
  return image;
}

}  // namespace hil::harness
