// The firmware's NVM image (docs/firmware.md, "NVM image"), written by the PC side: calibration matrices
// and the thermal table of gyro offsets. Written from the specification, not with the firmware's code,
// so that a run whose firmware accepts the image checks the format on both sides.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "hil/v1/frames.pb.h"

namespace hil::harness {

inline constexpr std::size_t kNvmImageBytes = 368;
inline constexpr std::size_t kNvmTableRows = 16;

struct NvmThermalRow {
  float temperature_c = 0;
  std::array<float, 3> gyro_offset_v{};  // x, y, z: at the gyro output before the gain stage, vs the nominal null
};

struct NvmContents {
  std::array<std::array<float, 3>, 3> accelerometer_matrix{};  // physical = M · codes + b, m/s²
  std::array<float, 3> accelerometer_offset{};
  std::array<std::array<float, 3>, 3> gyroscope_matrix{};      // °/s
  std::array<float, 3> gyroscope_offset{};
  std::vector<NvmThermalRow> thermal;                          // 1 .. 16 rows, increasing temperature
};

// Until the oven calibration exists: the nominal calibration of the profile's chains, and a table of
// 16 rows (-10 .. 65 °C every 5 °C) of each gyro's nominal thermal drift (its profile's drift law,
// without the per-trial part e0, which only a calibration can know). zero_offsets: the same rows with
// zero offsets (thermal zeroing off).
NvmContents nvm_contents_from_profile(const hil::v1::DeviceProfile& profile, bool zero_offsets);

// The 368-byte image; throws std::invalid_argument for a table of 0 or more than 16 rows.
std::vector<std::uint8_t> serialise_nvm(const NvmContents& contents);

}  // namespace hil::harness
