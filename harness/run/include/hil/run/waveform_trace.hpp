// `hil run --trace FILE.fst [--trace-window T1:T2]`: the device's waveforms of a run (docs/waveforms.md).
// The device node writes a staging file beside FILE.fst; the run renames it to FILE.fst once the device
// has closed it and the run ended without a node failure, so a half-written trace never has the name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "hil/v1/frames.pb.h"

namespace hil::harness {

struct WaveformTraceRequest {
  std::filesystem::path fst_file;  // absolute
  int64_t t_begin_ns = 0;          // window, both ends included
  int64_t t_end_ns = 0;
};

// Checks --trace and --trace-window (empty: the whole run) against a run of `duration_s` virtual seconds;
// throws UsageError naming the option: a window that is not T1:T2 in seconds, T1 >= T2, T2 past the run's
// end, a window without --trace, a file not named *.fst, a folder that does not exist or is not writable,
// a file that exists without `force`, a file inside the run's folder `out_dir` (which the run replaces).
WaveformTraceRequest parse_waveform_trace(const std::string& fst_file, const std::string& window, double duration_s,
                                          bool force, const std::filesystem::path& out_dir);

// The staging file the device node writes for `request` (beside the final file, named after this process).
std::filesystem::path waveform_staging_file(const WaveformTraceRequest& request);

// The DeviceConfig field that makes the device trace.
hil::v1::WaveformTrace waveform_trace_config(const WaveformTraceRequest& request);

// The trace file of one run: removes the staging file unless finish() renamed it.
class WaveformTraceFile {
 public:
  explicit WaveformTraceFile(const std::optional<WaveformTraceRequest>& request) : request_(request) {}
  ~WaveformTraceFile();
  WaveformTraceFile(const WaveformTraceFile&) = delete;
  WaveformTraceFile& operator=(const WaveformTraceFile&) = delete;

  // After the nodes stopped: renames the staging file to its name when `nodes_ok` (throws
  // std::runtime_error naming the file if that fails); returns summary.json's "trace" (null without --trace).
  nlohmann::json finish(bool nodes_ok);

 private:
  std::optional<WaveformTraceRequest> request_;
};

}  // namespace hil::harness
