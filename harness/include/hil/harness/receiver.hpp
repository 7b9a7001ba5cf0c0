// The PC side of the link: decodes the radio stream, converts codes to physical units with the nominal
// profile, writes samples.csv and compares the decoded signals with the truth.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hil/device/analog_chain.hpp"
#include "hil/harness/csv.hpp"
#include "hil/harness/pose_comparison.hpp"
#include "hil/harness/radio_decoder.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::harness {

class Receiver {
 public:
  // samples_csv empty: decode and compare, write nothing.
  Receiver(const hil::v1::DeviceProfile& profile, const std::filesystem::path& samples_csv);

  // One truth sample (the harness passes them at the truth rate) for the comparison.
  void add_truth(const hil::v1::RigStateBatch& batch, uint32_t index);
  void on_radio(const hil::v1::RadioChunk& chunk);
  void finish();

  const RadioCounters& counters() const { return decoder_.counters(); }
  // Adds "channels" (decoded statistics and error against truth) and "firmware_status" to the summary.
  void report(nlohmann::json& summary) const;

  // Writes channels.svg: each channel decoded beside the truth delayed by the filter lag.
  void write_plot(const std::filesystem::path& file, const std::string& title) const;

  // Delay of the decoded signal behind the truth: the low-pass filter's group delay at low frequency,
  // 1 / (Q ω0) (docs/analog-chain.md).
  double filter_lag_s() const { return filter_lag_s_; }

  // The decoded accelerometer and gyro triads in the nominal conversion's SI units, for the reconstruction.
  DecodedImu decoded_imu() const;

 private:
  struct Channel {
    std::string name, unit;
    hil::v1::ChannelKind kind;
    int axis;                  // 0..2 for x, y, z
    double display_scale = 1;  // physical unit -> display unit (rad/s -> deg/s)
    hil::device::NominalConversion conversion;
    std::vector<double> decoded;   // display unit, one per decoded scan
    std::vector<double> truth;     // display unit, one per truth sample
  };
  void on_packets();

  RadioDecoder decoder_;
  std::vector<Channel> channels_;  // in mux order
  std::vector<double> decoded_t_s_;
  std::vector<double> truth_t_s_;
  CsvWriter csv_;
  double filter_lag_s_;
  uint64_t sample_packets_ = 0, status_packets_ = 0;
  std::optional<StatusPayload> last_status_;
};

// The result table printed by `hil run` (and written as summary.txt).
std::string format_table(const nlohmann::json& summary);

}  // namespace hil::harness
