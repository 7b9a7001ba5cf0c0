// `hil characterize`: a bench characterisation of the device's seven analog chains, driven in-process as a
// lab's signal generator would drive the sensor inputs (no lockstep, no firmware, no radio): sensor model ->
// analog chain -> Verilated SAR ADC -> codes -> NominalConversion. It measures
//   - the Bode response (magnitude and phase) of a sine sweep against sensitivity × G × H(j2πf),
//   - the static transfer of a staircase of DC inputs (linearity, slope against nominal),
//   - the noise and the resolution of a static record,
//   - the overlapping Allan deviation of the same static record against the white-noise line,
// and writes each as CSV and PNG beside characterization.json (every figure, each check with its tolerance
// and its result). Method, expectations and figures: docs/characterization.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hil/v1/frames.pb.h"

namespace hil::harness {

struct CharacterizeOptions {
  uint64_t seed = 1;                    // seeds the sensors' per-trial errors and the chains' noise
  std::vector<std::string> channels;    // channel names; empty: all seven
  // Sweep frequencies; empty: 24 log-spaced from 0.5 to 100 Hz, plus fc × {0.95, 0.98, 1, 1.02, 1.05}
  // so that the -3 dB crossing and the phase at fc are measured, not extrapolated.
  std::vector<double> sweep_frequencies_hz;
  // Sine amplitude as a fraction of each channel's usable half-span (the sensor range intersected with
  // what the amplifier rails let through): large, so that quantisation is small against the signal even
  // at 100 Hz where |H| = 0.02.
  double sweep_amplitude_fraction = 0.8;
  double sweep_settle_s = 0.5;          // the filter's transient is e^-31 after 0.5 s
  double sweep_min_record_s = 1.0;      // at least this long, in whole periods (at least one)
  // Scan period of the sweep: a prime number of µs (about 2.05 kHz), so that the drive frequencies are
  // not commensurate with the scan rate and the quantisation error does not lock to the sine's phase.
  int64_t sweep_scan_period_ns = 487'000;
  int static_points = 21;               // staircase across the usable span
  double static_dwell_s = 0.25;         // record per staircase step
  double allan_duration_s = 600;        // static record of the noise and Allan analysis, virtual seconds
  int64_t static_scan_period_ns = 5'000'000;  // 200 Hz: the firmware's scan rate
  std::filesystem::path out_dir;        // empty: compute only, write nothing
};

// Runs the whole characterisation of `profile` and returns characterization.json's content. With out_dir,
// writes bode.csv/png, static.csv/png, noise.csv, allan.csv/png and characterization.json there (the
// folder must exist). Throws std::invalid_argument for bad options (an unknown channel name, no
// frequency, ...), std::runtime_error when rsvg-convert (Debian package librsvg2-bin) is missing.
nlohmann::json characterize(const hil::v1::DeviceProfile& profile, const CharacterizeOptions& options);

// The key figures of a result as a short text table (what `hil characterize` prints).
std::string characterization_table(const nlohmann::json& result);

// Overlapping Allan deviation of samples spaced tau0_s apart, at averaging factors m (tau = m·tau0_s).
std::vector<double> overlapping_allan_deviation(const std::vector<double>& samples, const std::vector<int64_t>& m);

}  // namespace hil::harness
