// The comparison of two runs' streams (hil/run/run_streams.hpp) stream by stream down to the first
// divergence (`hil diff`, docs/testing.md "Golden runs and the first divergence").
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hil/run/run_streams.hpp"

namespace hil::harness {

// Where two runs first differ in one stream, and how much they differ over all of it.
struct StreamDiff {
  std::string stream;
  size_t records_a = 0, records_b = 0;
  size_t records_differing = 0;              // records compared index by index, beyond tolerance
  struct First {
    size_t index = 0;
    double t_s = 0;
    int64_t sequence = -1;
    std::string field;                       // "(missing)" when one run's stream ended
    std::string value_a, value_b;
  };
  std::optional<First> first;
  std::map<std::string, double> max_abs_difference;  // per field, over every record compared
  bool differs() const { return first.has_value(); }
};

// Compares stream by stream (records by index; a value differs when |a − b| > the stream's tolerance,
// 0 for any stream not in `tolerances`).
std::vector<StreamDiff> diff_streams(const std::vector<Stream>& a, const std::vector<Stream>& b,
                                     const std::map<std::string, double>& tolerances);

// The first divergence over all streams as one line ("first divergence: stream scans, ..."), or
// "no divergence ...".
std::string first_divergence_text(const std::vector<StreamDiff>& diffs);

// The report `hil diff` prints: the first divergence over all streams (earliest virtual time), then
// one line per stream.
std::string format_diff(const std::vector<StreamDiff>& diffs);
nlohmann::json diff_json(const std::vector<StreamDiff>& diffs);

}  // namespace hil::harness
