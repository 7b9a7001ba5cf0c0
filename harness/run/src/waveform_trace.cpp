#include "hil/run/waveform_trace.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <system_error>

#include "hil/device/adc_waveform.hpp"
#include "hil/report/file_io.hpp"
#include "hil/run/runner.hpp"

namespace hil::harness {
namespace {

namespace fs = std::filesystem;

// One end of --trace-window: a plain decimal number of seconds.
double window_end_s(const std::string& text, const std::string& window) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double s = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(s)) {
    throw UsageError("--trace-window: '" + window + "': expected T1:T2 in virtual seconds (e.g. 0.5:0.6)");
  }
  return s;
}

// The FST header's date field (FST's header block: the date's 119 bytes at offset 202, written by the
// FST writer from the wall clock). Replaced by a fixed text, so that one scenario and seed give the same
// trace file byte for byte.
constexpr std::streamoff kFstDateOffset = 202;
constexpr size_t kFstDateBytes = 119;
constexpr char kFstDate[] = "virtual time (no wall-clock date: one scenario and seed, one file)";
static_assert(sizeof kFstDate <= kFstDateBytes);

void replace_fst_date(const fs::path& file) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  char header[kFstDateOffset + kFstDateBytes];
  if (!f || !f.read(header, sizeof header)) throw std::runtime_error(file.string() + ": no FST header to read");
  // Block type 0 (the header) first, then its length, big-endian.
  uint64_t length = 0;
  for (int i = 1; i <= 8; ++i) length = (length << 8) | static_cast<unsigned char>(header[i]);
  if (header[0] != 0 || length < static_cast<uint64_t>(kFstDateOffset + kFstDateBytes)) {
    throw std::runtime_error(file.string() + ": not an FST header block");
  }
  char date[kFstDateBytes] = {};
  std::copy(std::begin(kFstDate), std::end(kFstDate), date);
  f.seekp(kFstDateOffset);
  f.write(date, sizeof date);
  f.close();
  if (!f) throw std::runtime_error("writing " + file.string() + " failed (disk full?)");
}

}  // namespace

WaveformTraceRequest parse_waveform_trace(const std::string& fst_file, const std::string& window, double duration_s,
                                          bool force, const fs::path& out_dir) {
  if (fst_file.empty()) {
    if (!window.empty()) throw UsageError("--trace-window: needs --trace FILE.fst");
    throw UsageError("--trace: needs a file name");
  }
  WaveformTraceRequest request;
  request.fst_file = fs::absolute(fst_file).lexically_normal();
  if (request.fst_file.extension() != ".fst") {
    throw UsageError("--trace: " + fst_file + ": the waveforms are written as FST; name the file *.fst");
  }
  const fs::path folder = request.fst_file.parent_path();
  const fs::path run_dir = fs::absolute(out_dir).lexically_normal();
  const auto inside = std::mismatch(run_dir.begin(), run_dir.end(), request.fst_file.begin(), request.fst_file.end());
  if (!out_dir.empty() && inside.first == run_dir.end()) {
    throw UsageError("--trace: " + fst_file + " is inside the run's folder " + out_dir.string() +
                     ", which the run writes whole or replaces; put the trace beside it");
  }
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw UsageError("--trace: " + fst_file + ": folder " + folder.string() + " does not exist");
  if (::access(folder.c_str(), W_OK | X_OK) != 0) throw UsageError("--trace: " + fst_file + ": folder " + folder.string() + " is not writable");
  if (fs::is_directory(request.fst_file, ec)) throw UsageError("--trace: " + fst_file + " is a folder");
  if (fs::exists(request.fst_file, ec) && !force) throw UsageError("--trace: " + fst_file + " exists (use --force to replace it)");

  const int64_t duration_ns = static_cast<int64_t>(std::llround(duration_s * 1e9));
  request.t_end_ns = duration_ns;
  if (!window.empty()) {
    const auto colon = window.find(':');
    if (colon == std::string::npos) {
      throw UsageError("--trace-window: '" + window + "': expected T1:T2 in virtual seconds (e.g. 0.5:0.6)");
    }
    const double t1_s = window_end_s(window.substr(0, colon), window);
    const double t2_s = window_end_s(window.substr(colon + 1), window);
    if (t1_s < 0) throw UsageError("--trace-window: '" + window + "': T1 must be >= 0");
    if (t1_s >= t2_s) throw UsageError("--trace-window: '" + window + "': T1 must be before T2");
    request.t_begin_ns = static_cast<int64_t>(std::llround(t1_s * 1e9));
    request.t_end_ns = static_cast<int64_t>(std::llround(t2_s * 1e9));
    if (request.t_end_ns > duration_ns) {
      throw UsageError("--trace-window: '" + window + "': T2 is past the run's end (" + std::to_string(duration_s) + " s)");
    }
    if (request.t_begin_ns >= request.t_end_ns) {
      throw UsageError("--trace-window: '" + window + "': shorter than a nanosecond");
    }
  }
  return request;
}

fs::path waveform_staging_file(const WaveformTraceRequest& request) {
  const fs::path& file = request.fst_file;
  return file.parent_path() / ("." + file.filename().string() + ".partial-" + std::to_string(::getpid()));
}

hil::v1::WaveformTrace waveform_trace_config(const WaveformTraceRequest& request) {
  hil::v1::WaveformTrace trace;
  trace.set_fst_file(waveform_staging_file(request).string());
  trace.set_t_begin_ns(request.t_begin_ns);
  trace.set_t_end_ns(request.t_end_ns);
  return trace;
}

WaveformTraceFile::~WaveformTraceFile() {
  if (!request_) return;
  std::error_code ignored;
  const fs::path staged = waveform_staging_file(*request_);
  fs::remove(staged, ignored);
  fs::remove(staged.string() + ".hier", ignored);  // the FST writer's hierarchy scratch file, if it was killed
}

nlohmann::json WaveformTraceFile::finish(bool nodes_ok) {
  if (!request_) return nullptr;
  const fs::path staged = waveform_staging_file(*request_);
  nlohmann::json trace = {{"file", request_->fst_file.string()},
                          {"window_s", {{"begin", static_cast<double>(request_->t_begin_ns) / 1e9},
                                        {"end", static_cast<double>(request_->t_end_ns) / 1e9}}},
                          {"signal_count", hil::device::waveform_signals().size()},
                          {"written", false}};
  std::error_code ec;
  if (!nodes_ok || !fs::is_regular_file(staged, ec)) {
    trace["not_written_because"] = nodes_ok ? "the device wrote no file" : "a node failed";
    return trace;
  }
  replace_fst_date(staged);
  write_staged(request_->fst_file, [&](const fs::path& target) {
    fs::rename(staged, target);  // throws filesystem_error naming both
  });
  trace["written"] = true;
  return trace;
}

}  // namespace hil::harness
