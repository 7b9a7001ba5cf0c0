// The PC side of the link: decodes the radio stream, converts codes to physical units with the nominal
// profile, writes samples.csv and compares the decoded signals with the truth.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hil/device/analog_chain.hpp"
#include "hil/radio/decoded_imu.hpp"
#include "hil/report/csv.hpp"
#include "hil/report/plot.hpp"
#include "hil/report/spill_file.hpp"
#include "hil/radio/decoder.hpp"
#include "hil/v1/frames.pb.h"

namespace hil::harness {

class Receiver {
 public:
  // samples_csv empty: decode and compare, write nothing. Without `plot`, nothing is decimated for
  // channels.svg, and write_plot may not be called.
  Receiver(const hil::v1::DeviceProfile& profile, const std::filesystem::path& samples_csv, bool plot = true);

  // One truth sample (the harness passes them at the truth rate) for the comparison.
  void add_truth(const hil::v1::RigStateBatch& batch, uint32_t index);
  void on_radio(const hil::v1::RadioChunk& chunk);
  void finish();

  const RadioCounters& counters() const { return decoder_.counters(); }
  // The sender's last sequence number: the packets after the last one received are counted as missing.
  void count_missing_at_end(std::uint16_t last_sequence_sent) { decoder_.count_missing_at_end(last_sequence_sent); }
  // Scans decoded so far.
  size_t decoded_scans() const { return scans_.size(); }
  // Adds "channels" (decoded statistics and error against truth) and "firmware_status" to the summary.
  void report(nlohmann::json& summary) const;

  // Writes channels.svg: each channel decoded beside the truth delayed by the filter lag.
  void write_plot(const std::filesystem::path& file, const std::string& title) const;

  // Acknowledgements decoded since the last call, each with its packet's device time (µs).
  std::vector<std::pair<AckPayload, int64_t>> take_acks();

  // Delay of the decoded signal behind the truth: the low-pass filter's group delay at low frequency,
  // 1 / (Q ω0) (docs/analog-chain.md).
  double filter_lag_s() const { return filter_lag_s_; }

  // The decoded accelerometer and gyro triads in the nominal conversion's SI units, for the reconstruction.
  DecodedImu decoded_imu() const;
  // The same scans one by one, in order, without holding them (a long run's record stays on disk).
  void for_each_decoded_scan(const DecodedScanVisitor& visit) const;

  // The channels in mux order, as the summary's "channels" names them, and the index of one (nullopt:
  // no such channel).
  std::vector<std::string> channel_names() const;
  std::optional<size_t> channel_index(const std::string& name) const;
  // Every decoded scan in order, as the summary's "channels" compares it: its time, its values in the
  // display unit (one per channel, mux order) and the truth at t − filter lag, linearly interpolated on
  // the truth grid, in the same unit (nullptr where the truth does not cover that instant). The
  // pointers are valid during the call.
  void for_each_scan(const std::function<void(double t_s, const double* decoded, const double* truth)>& visit) const;

 private:
  struct Channel {
    std::string name, unit;
    hil::v1::ChannelKind kind;
    int axis;                  // 0..2 for x, y, z
    double display_scale = 1;  // physical unit -> display unit (rad/s -> deg/s)
    hil::device::NominalConversion conversion;
    SeriesDecimator decoded_plot, truth_plot;  // channels.svg, bounded whatever the run's length
  };
  void on_packets();
  double display_value(size_t channel, std::uint16_t code) const {
    return channels_[channel].conversion.code_to_unit(code) * channels_[channel].display_scale;
  }

  RadioDecoder decoder_;
  std::vector<Channel> channels_;  // in mux order
  // The decoded scans as their device time (µs) and codes, on disk (a long run's record is not held):
  // the values are the conversion of the codes, recomputed bit for bit when asked.
  SpillFile scans_;
  // Scan k's time (s) and codes, from the record scans_ holds.
  static double scan_t_s(const double* scan) { return static_cast<double>(static_cast<std::int64_t>(scan[0])) * 1e-6; }
  static std::uint16_t scan_code(const double* scan, size_t channel) { return static_cast<std::uint16_t>(scan[1 + channel]); }
  // The truth at the truth rate (a long run's largest stream): t_s, then one value per channel.
  SpillFile truth_;
  double truth_first_t_s_ = 0, truth_last_t_s_ = 0;
  CsvWriter csv_;
  double filter_lag_s_;
  bool plot_ = true;
  uint64_t sample_packets_ = 0, status_packets_ = 0;
  std::optional<StatusPayload> last_status_;
  void on_status(const DecodedPacket& packet, const StatusPayload& status);
  std::vector<std::pair<AckPayload, int64_t>> acks_;
  uint64_t ack_packets_ = 0;
  uint64_t payload_rejected_ = 0;  // CRC-good packets whose payload disagrees with itself
  // The status stream over the run: every fault bit seen, resets seen, the end-to-end check.
  uint16_t fault_flags_seen_ = 0;
  std::vector<std::pair<int64_t, uint16_t>> fault_flags_raised_;  // status time (µs), bits set since the previous status
  uint64_t status_with_faults_ = 0;
  std::vector<std::pair<int64_t, StatusPayload>> reboots_;  // first status after each change of `resets`
  uint32_t e2e_crc_state_ = kRadioCrc32Init;
  uint64_t e2e_packets_ = 0;
  bool e2e_clean_ = false;  // no gap since the previous status packet: its interval can be checked
  uint64_t e2e_checked_ = 0, e2e_failed_ = 0, e2e_unverifiable_ = 0;
  bool gap_since_status_ = false;  // a packet since the previous status packet had missing_before > 0
};

// Names for summary.json: a status packet's fields, its fault bits, a reset cause.
nlohmann::json status_json(const StatusPayload& status);
std::vector<std::string> fault_flag_names(std::uint16_t flags);
std::string reset_cause_name(std::uint8_t cause);

// The result table printed by `hil run` (and written as summary.txt).
std::string format_table(const nlohmann::json& summary);

}  // namespace hil::harness
