// The bench characterisation of the analog chains (docs/characterization.md).
#include "hil/analysis/characterize.hpp"

#include "hil/device/adc_errors.hpp"
#include "hil/report/csv.hpp"
#include "hil/report/plot.hpp"
#include "hil/report/statistics.hpp"


#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "hil/device/analog_chain.hpp"
#include "hil/device/sar_adc.hpp"
#include "hil/device/sensor_model.hpp"
#include "hil/report/file_io.hpp"


namespace hil::harness {

namespace {

using json = nlohmann::json;
using hil::device::AnalogChain;
using hil::device::NominalConversion;
using hil::device::SarAdc;
using hil::device::SensorModel;

constexpr double kPi = std::numbers::pi;
constexpr double kRadToDeg = 180.0 / kPi;
constexpr double kStandardGravity_m_s2 = 9.80665;  // the profile loader's g (config.cpp)
constexpr double kRestTemperatureC = 25.0;         // the sensors' reference temperature
// Paper III.A: "resolution better than 0.04 deg/s and 2e-4 g".
constexpr double kPaperGyroResolutionDegS = 0.04;
constexpr double kPaperAccResolutionG = 2e-4;
// A Gaussian noise of at least 0.4 LSB makes the quantisation error uniform and independent of the input
// (the characteristic function of the noise at 2π/LSB is e^{-2π²σ²/LSB²} < 0.05): "dithered".
constexpr double kDitherMinLsb = 0.4;

// ---------------------------------------------------------------------------------------------------------
// Channels

struct Channel {
  int index = 0;                       // in profile.channels
  const hil::v1::AnalogChannel* spec = nullptr;
  std::string name, unit;              // unit: display unit (m/s², deg/s, °C)
  std::string unit_tag;                // for CSV/JSON: m_s2, deg_s, c
  double display_scale = 1;            // SI input unit -> display unit
  std::optional<NominalConversion> conversion;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // nominal sensitive axis
  double rest_unit = 0;                // static input: 0, or 25 °C for the thermal sensor
  double usable_lo_unit = 0, usable_hi_unit = 0;   // sensor range ∩ what the amplifier rails pass
  double lsb_unit = 0;
};

Eigen::Vector3d axis_of(hil::v1::Axis axis) {
  switch (axis) {
    case hil::v1::AXIS_X: return Eigen::Vector3d::UnitX();
    case hil::v1::AXIS_Y: return Eigen::Vector3d::UnitY();
    case hil::v1::AXIS_Z: return Eigen::Vector3d::UnitZ();
    default: return Eigen::Vector3d::Zero();
  }
}

std::vector<Channel> make_channels(const hil::v1::DeviceProfile& profile) {
  std::vector<Channel> out;
  for (int i = 0; i < profile.channels_size(); ++i) {
    const auto& c = profile.channels(i);
    Channel ch;
    ch.index = i;
    ch.spec = &c;
    ch.name = c.name();
    ch.conversion.emplace(c, profile);
    ch.axis = axis_of(c.axis());
    switch (c.kind()) {
      case hil::v1::CHANNEL_KIND_ACCELEROMETER: ch.unit = "m/s²"; ch.unit_tag = "m_s2"; break;
      case hil::v1::CHANNEL_KIND_GYROSCOPE:
        ch.unit = "deg/s";
        ch.unit_tag = "deg_s";
        ch.display_scale = kRadToDeg;
        break;
      default:
        ch.unit = "°C";
        ch.unit_tag = "c";
        ch.rest_unit = kRestTemperatureC;
        break;
    }
    const double rail_lo = ch.conversion->adc_v_to_unit(profile.amplifier_rail_low_v());
    const double rail_hi = ch.conversion->adc_v_to_unit(profile.amplifier_rail_high_v());
    ch.usable_lo_unit = std::max(c.range_min_unit(), std::min(rail_lo, rail_hi));
    ch.usable_hi_unit = std::min(c.range_max_unit(), std::max(rail_lo, rail_hi));
    if (!(ch.usable_lo_unit < ch.rest_unit && ch.rest_unit < ch.usable_hi_unit)) {
      throw std::invalid_argument("channel " + ch.name + ": its rest input " + std::to_string(ch.rest_unit) +
                                  " is outside its usable span");
    }
    ch.lsb_unit = ch.conversion->lsb_unit();
    out.push_back(std::move(ch));
  }
  return out;
}


// ---------------------------------------------------------------------------------------------------------
// The bench: sensors of one trial, fresh chains per record, the Verilated ADC triggered on a timer.

struct BenchSample {
  std::array<uint16_t, 7> code{};  // by profile channel index
  std::array<double, 7> t_s{};     // sample-and-hold instant of each channel
  std::array<double, 7> held_v{};  // the analog value the ADC held (before quantisation)
};

class Bench {
 public:
  // Drive: the true quantity of channel `index` at time t_s, in its SI input unit (°C for the thermal).
  using Drive = std::function<double(size_t index, double t_s)>;

  Bench(const hil::v1::DeviceProfile& profile, const std::vector<Channel>& channels, uint64_t seed)
      : profile_(profile), channels_(channels), seed_(seed) {
    for (const auto& c : channels_) sensors_.emplace_back(*c.spec, seed);
    channel_of_mux_.fill(-1);
    for (const auto& c : channels_) channel_of_mux_[c.spec->mux_input()] = c.index;
  }

  const SensorModel& sensor(size_t index) const { return sensors_[index]; }

  // What the sensor senses for the true quantity x (its per-trial errors at the reference temperature);
  // its output offset goes to the chain after the range clamp, as in the device (device_node.cpp).
  double sensed(size_t index, double x) const {
    const auto& c = channels_[index];
    if (c.spec->kind() == hil::v1::CHANNEL_KIND_THERMAL) return sensors_[index].sensed(Eigen::Vector3d::Zero(), x);
    return sensors_[index].sensed(c.axis * x, kRestTemperatureC);
  }

  // Runs fresh chains from their DC steady state at t = 0 for duration_s, with ADC triggers every
  // scan_period_ns from first_trigger_ns; returns every completed scan. Every record builds its chains from
  // the trial's seed, as the device does, so that whatever a chain draws per trial is the same in each
  // record (its noise sequence then restarts with each record, which no measurement here averages across).
  std::vector<BenchSample> run(const Drive& drive, double duration_s, int64_t scan_period_ns, int64_t first_trigger_ns) const {
    const int64_t step_ns = profile_.analog_step_ns();
    const auto steps = static_cast<int64_t>(std::ceil(duration_s * 1e9 / static_cast<double>(step_ns)));
    std::vector<AnalogChain> chains;
    chains.reserve(channels_.size());
    for (const auto& c : channels_) chains.emplace_back(*c.spec, profile_, seed_);
    for (size_t c = 0; c < channels_.size(); ++c) chains[c].set_sensor_offset_unit(sensors_[c].offset(kRestTemperatureC));
    std::vector<std::vector<double>> history(channels_.size());
    for (size_t c = 0; c < channels_.size(); ++c) {
      chains[c].reset_steady(sensed(c, drive(c, 0.0)));
      history[c].push_back(chains[c].output_v());
    }
    int64_t history_t0_ns = 0;

    SarAdc::Params params;
    params.clock_hz = profile_.adc_clock_hz();
    params.reference_v = profile_.adc_reference_v();
    params.channels = SarAdc::kMuxInputs;
    // The trial's ADC errors, as the device draws them.
    params.threshold_v = hil::device::draw_adc_errors(profile_, seed_).threshold_v;
    params.aperture_delay_ns = static_cast<int64_t>(std::llround(profile_.adc_aperture_delay_ns()));
    params.aperture_jitter_rms_ns = profile_.adc_aperture_jitter_rms_ns();
    params.jitter_seed = seed_;
    SarAdc adc(params);

    struct Hold {
      unsigned mux;
      int64_t t_ns;
      double v;
    };
    std::vector<Hold> holds;
    // The device's own reading of its history: linear between grid points (device_node.cpp).
    const SarAdc::InputFn input = [&](unsigned mux, int64_t t_ns) {
      const int index = channel_of_mux_[mux];
      double v = 0.0;
      if (index >= 0) {
        const auto& h = history[static_cast<size_t>(index)];
        const int64_t offset_ns = std::max<int64_t>(0, t_ns - history_t0_ns);
        const auto k = static_cast<size_t>(offset_ns / step_ns);
        if (k + 1 >= h.size()) {
          v = h.back();
        } else {
          const double fraction = static_cast<double>(offset_ns - static_cast<int64_t>(k) * step_ns) / static_cast<double>(step_ns);
          v = h[k] + fraction * (h[k + 1] - h[k]);
        }
      }
      holds.push_back({mux, t_ns, v});
      return v;
    };

    std::vector<BenchSample> out;
    out.reserve(static_cast<size_t>(duration_s * 1e9 / static_cast<double>(scan_period_ns)) + 1);
    std::vector<SarAdc::Scan> completed;
    int64_t next_trigger_ns = first_trigger_ns;
    constexpr int64_t kChunkSteps = 1000;
    for (int64_t k = 0; k < steps;) {
      const int64_t n = std::min(kChunkSteps, steps - k);
      for (auto& h : history) h.erase(h.begin(), h.end() - 1);  // keep the previous chunk's last point
      history_t0_ns = k * step_ns;
      for (int64_t i = 1; i <= n; ++i) {
        const double t_s = static_cast<double>((k + i) * step_ns) * 1e-9;
        for (size_t c = 0; c < channels_.size(); ++c) history[c].push_back(chains[c].step(sensed(c, drive(c, t_s))));
      }
      k += n;
      const int64_t t_end_ns = k * step_ns;
      for (; next_trigger_ns <= t_end_ns; next_trigger_ns += scan_period_ns) {
        adc.run_until(next_trigger_ns, input, completed);
        adc.trigger(next_trigger_ns);
      }
      adc.run_until(t_end_ns, input, completed);
      for (const auto& scan : completed) {
        BenchSample s;
        for (unsigned m = 0; m < SarAdc::kMuxInputs; ++m) {
          const int index = channel_of_mux_[m];
          if (index < 0) continue;
          const auto i = static_cast<size_t>(index);
          s.code[i] = scan.codes[m];
          s.t_s[i] = static_cast<double>(scan.sample_t_ns[m]) * 1e-9;
          const auto hold = std::find_if(holds.begin(), holds.end(),
                                         [&](const Hold& h) { return h.mux == m && h.t_ns == scan.sample_t_ns[m]; });
          if (hold == holds.end()) throw std::logic_error("characterize: no held value for a converted channel");
          s.held_v[i] = hold->v;
        }
        holds.erase(std::remove_if(holds.begin(), holds.end(), [&](const Hold& h) { return h.t_ns <= scan.done_t_ns; }),
                    holds.end());
        out.push_back(s);
      }
      completed.clear();
    }
    return out;
  }

 private:
  const hil::v1::DeviceProfile& profile_;
  const std::vector<Channel>& channels_;
  uint64_t seed_;
  std::vector<SensorModel> sensors_;
  std::array<int, 7> channel_of_mux_{};
};

// ---------------------------------------------------------------------------------------------------------
// Analysis: the analytic response, sine fits, statistics, the Allan expectation

std::complex<double> lowpass_response(double f_hz, double fc_hz, double q) {
  const double w0 = 2 * kPi * fc_hz, w = 2 * kPi * f_hz;
  return w0 * w0 / std::complex<double>(w0 * w0 - w * w, w * w0 / q);
}

double wrap_deg(double deg) {
  while (deg > 180) deg -= 360;
  while (deg <= -180) deg += 360;
  return deg;
}

struct SineFit {
  double amplitude = 0, phase_rad = 0, offset = 0;
  size_t samples = 0;
};

// Least squares of y = a sin(ωt) + b cos(ωt) + c = R sin(ωt + φ) + c over the samples in [t0, t1).
SineFit fit_sine(const std::vector<double>& t_s, const std::vector<double>& y, double f_hz, double t0_s, double t1_s) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  SineFit fit;
  const double w = 2 * kPi * f_hz;
  for (size_t i = 0; i < t_s.size(); ++i) {
    if (t_s[i] < t0_s || t_s[i] >= t1_s) continue;
    const Eigen::Vector3d row(std::sin(w * t_s[i]), std::cos(w * t_s[i]), 1.0);
    normal += row * row.transpose();
    rhs += row * y[i];
    ++fit.samples;
  }
  if (fit.samples < 4) throw std::invalid_argument("characterize: too few samples in a sine fit at " + std::to_string(f_hz) + " Hz");
  const Eigen::Vector3d p = normal.ldlt().solve(rhs);
  fit.amplitude = std::hypot(p[0], p[1]);
  fit.phase_rad = std::atan2(p[1], p[0]);
  fit.offset = p[2];
  return fit;
}

// Autocovariance of white noise through H(s) = w0²/(s² + (w0/Q)s + w0²), normalised to 1 at lag 0.
double lowpass_autocorrelation(double lag_s, double fc_hz, double q) {
  const double w0 = 2 * kPi * fc_hz, a = w0 / (2 * q), u = std::abs(lag_s);
  const double d = 1 - 1 / (4 * q * q);
  if (d > 1e-12) {
    const double b = w0 * std::sqrt(d);
    return std::exp(-a * u) * (std::cos(b * u) + a / b * std::sin(b * u));
  }
  if (d < -1e-12) {
    const double b = w0 * std::sqrt(-d);
    return std::exp(-a * u) * (std::cosh(b * u) + a / b * std::sinh(b * u));
  }
  return std::exp(-a * u) * (1 + a * u);
}

// Allan variance of the filtered noise sampled every tau0_s, averaged over m samples, for variance 1:
// Var(Σ_{i<m} y_{i+m} − y_i) / (2 m²), summed exactly over the lags.
double filtered_allan_variance(int64_t m, double tau0_s, double fc_hz, double q) {
  double var = 0;
  const auto r = [&](int64_t k) { return lowpass_autocorrelation(static_cast<double>(k) * tau0_s, fc_hz, q); };
  for (int64_t k = -(m - 1); k <= m - 1; ++k) {
    var += static_cast<double>(m - std::abs(k)) * (2 * r(k) - r(k + m) - r(k - m));
  }
  return var / (2.0 * static_cast<double>(m) * static_cast<double>(m));
}

const std::array<const char*, 7> kColours = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#17becf"};

json check(const std::string& name, const std::string& channel, double value, double expected, double tolerance,
           const std::string& tolerance_kind, const std::string& unit) {
  const double deviation = tolerance_kind == "relative" ? value / expected - 1 : value - expected;
  const bool pass = std::isfinite(value) && std::abs(deviation) <= tolerance;
  return json{{"name", name},          {"channel", channel},       {"value", value}, {"expected", expected},
              {"tolerance", tolerance}, {"tolerance_kind", tolerance_kind}, {"unit", unit},  {"pass", pass}};
}

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

// ---------------------------------------------------------------------------------------------------------

std::vector<double> overlapping_allan_deviation(const std::vector<double>& samples, const std::vector<int64_t>& m_list) {
  const auto n = static_cast<int64_t>(samples.size());
  // Cumulative sums of the samples less the first one (a constant record gives exactly 0; the Allan
  // variance does not depend on a constant shift).
  std::vector<double> x(samples.size() + 1, 0.0);
  for (size_t i = 0; i < samples.size(); ++i) x[i + 1] = x[i] + (samples[i] - samples.front());
  std::vector<double> out;
  for (int64_t m : m_list) {
    if (m < 1 || 2 * m > n) throw std::invalid_argument("overlapping_allan_deviation: m out of range");
    const int64_t terms = n - 2 * m + 1;
    double sum = 0;
    for (int64_t k = 0; k < terms; ++k) {
      const double d = x[static_cast<size_t>(k + 2 * m)] - 2 * x[static_cast<size_t>(k + m)] + x[static_cast<size_t>(k)];
      sum += d * d;
    }
    out.push_back(std::sqrt(sum / (2.0 * static_cast<double>(m) * static_cast<double>(m) * static_cast<double>(terms))));
  }
  return out;
}

namespace {

// ---------------------------------------------------------------------------------------------------------
// The study: what its sections share, then one function per section (docs/characterization.md).

struct BodePoint {
  double f_hz, drive, amplitude, gain_phys, gain_elec, expected_mag, phase_deg, expected_phase_deg;
  size_t samples;
};
struct StaticPoint {
  double input, mean_code, expected_code, decoded_mean, decoded_std;
};
struct AllanRow {
  double tau, adev, white, expected, quant_adev, quant_line;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The chains, the bench, the model's constants, what each section measured and the checks so far.
struct Study {
  Study(const hil::v1::DeviceProfile& p, const CharacterizeOptions& o)
      : profile(p), options(o), all(make_channels(p)), fc(p.filter_cutoff_hz()), q(p.filter_q()),
        gain(p.amplifier_gain()), enbw_hz(kPi * q * fc / 2), bench(p, all, o.seed) {}
  Study(const Study&) = delete;
  Study& operator=(const Study&) = delete;

  const hil::v1::DeviceProfile& profile;
  const CharacterizeOptions& options;
  const std::vector<Channel> all;  // before `bench`, which keeps a reference to it
  std::vector<size_t> selected;
  const double fc, q, gain;
  const double enbw_hz;  // docs/analog-chain.md
  Bench bench;
  std::vector<double> frequencies;
  json checks = json::array();

  std::vector<std::vector<BodePoint>> bode;
  std::vector<std::vector<StaticPoint>> stairs;
  std::vector<std::vector<double>> static_deviation_pct;
  std::vector<int64_t> m_list;
  std::vector<std::vector<AllanRow>> allan_rows;
  std::vector<double> paper_resolution;  // per channel, SI input unit; NaN: the paper states none
};

// The channels named in `names` (all when empty), each once; throws std::invalid_argument for an unknown name.
std::vector<size_t> select_channels(const std::vector<Channel>& all, const std::vector<std::string>& names) {
  std::vector<size_t> selected;
  if (names.empty()) {
    for (size_t i = 0; i < all.size(); ++i) selected.push_back(i);
    return selected;
  }
  for (const auto& name : names) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const Channel& c) { return c.name == name; });
    if (it == all.end()) {
      std::string known;
      for (const auto& c : all) known += (known.empty() ? "" : ", ") + c.name;
      throw std::invalid_argument("--channels: no channel '" + name + "' (the profile has " + known + ")");
    }
    const auto index = static_cast<size_t>(it - all.begin());
    if (std::find(selected.begin(), selected.end(), index) == selected.end()) selected.push_back(index);
  }
  return selected;
}

// Throws std::invalid_argument naming the first option out of its range.
void check_options(const CharacterizeOptions& options) {
  if (!(options.allan_duration_s >= 10)) throw std::invalid_argument("allan duration: must be >= 10 s");
  if (options.static_points < 3) throw std::invalid_argument("static points: must be >= 3");
  if (!(options.sweep_amplitude_fraction > 0 && options.sweep_amplitude_fraction <= 1)) {
    throw std::invalid_argument("sweep amplitude fraction: must be in (0, 1]");
  }
  if (options.sweep_scan_period_ns <= 0 || options.static_scan_period_ns <= 0) throw std::invalid_argument("scan period: must be > 0");
}

// The sweep's frequencies, sorted and unique: the options' own or the default log grid plus points around fc.
std::vector<double> sweep_frequencies(const CharacterizeOptions& options, double fc) {
  std::vector<double> frequencies = options.sweep_frequencies_hz;
  if (frequencies.empty()) {
    constexpr int kLogPoints = 24;
    for (int i = 0; i < kLogPoints; ++i) frequencies.push_back(0.5 * std::pow(200.0, i / double(kLogPoints - 1)));
    for (double r : {0.95, 0.98, 1.0, 1.02, 1.05}) frequencies.push_back(fc * r);
  }
  for (double f : frequencies) {
    if (!(f > 0) || !std::isfinite(f)) throw std::invalid_argument("sweep frequency: must be > 0, got " + std::to_string(f));
    if (f > 0.25e9 / static_cast<double>(options.sweep_scan_period_ns)) {
      throw std::invalid_argument("sweep frequency " + std::to_string(f) + " Hz: above a quarter of the scan rate");
    }
  }
  std::sort(frequencies.begin(), frequencies.end());
  frequencies.erase(std::unique(frequencies.begin(), frequencies.end()), frequencies.end());
  return frequencies;
}

json model_json(const Study& s) {
  return {{"amplifier_gain", s.gain},
          {"amplifier_gain_db", 20 * std::log10(s.gain)},
          {"filter_cutoff_hz", s.fc},
          {"filter_q", s.q},
          {"enbw_hz", s.enbw_hz},
          {"analog_step_ns", s.profile.analog_step_ns()},
          {"adc_bits", s.profile.adc_bits()},
          {"adc_reference_v", s.profile.adc_reference_v()}};
}

// ----- Bode sweep ------------------------------------------------------------------------------------

// Sine drives at every frequency, each channel's decoded output fitted with a sine: fills s.bode.
void measure_bode(Study& s) {
  const auto& all = s.all;
  s.bode.assign(all.size(), {});
  std::vector<double> amplitude(all.size(), 0.0);
  for (size_t i : s.selected) {
    const auto& c = all[i];
    amplitude[i] = s.options.sweep_amplitude_fraction * std::min(c.usable_hi_unit - c.rest_unit, c.rest_unit - c.usable_lo_unit);
  }
  for (const double f : s.frequencies) {
    const double periods = std::max(1.0, std::ceil(s.options.sweep_min_record_s * f));
    const double t0 = s.options.sweep_settle_s, t1 = t0 + periods / f;
    const double w = 2 * kPi * f;
    const auto drive = [&](size_t i, double t_s) { return all[i].rest_unit + amplitude[i] * std::sin(w * t_s); };
    const auto samples = s.bench.run(drive, t1 + 0.001, s.options.sweep_scan_period_ns, s.options.sweep_scan_period_ns);
    for (size_t i : s.selected) {
      const auto& c = all[i];
      std::vector<double> t, y;
      for (const auto& sample : samples) {
        t.push_back(sample.t_s[i]);
        y.push_back(c.conversion->code_to_unit(sample.code[i]));
      }
      const SineFit fit = fit_sine(t, y, f, t0, t1);
      // What the sensor senses of the drive (its γ and tilt): the electrical gain is from its output volts.
      const double sensed_amplitude = std::abs(s.bench.sensed(i, c.rest_unit + amplitude[i]) - s.bench.sensed(i, c.rest_unit));
      const auto h = lowpass_response(f, s.fc, s.q);
      s.bode[i].push_back({f, amplitude[i], fit.amplitude, fit.amplitude / amplitude[i], fit.amplitude * s.gain / sensed_amplitude,
                           std::abs(h), 0.0, std::arg(h) * kRadToDeg, fit.samples});
      auto& p = s.bode[i].back();
      p.phase_deg = p.expected_phase_deg + wrap_deg(fit.phase_rad * kRadToDeg - p.expected_phase_deg);
    }
  }
}

// Pass-band: the lowest frequency; the -3 dB point relative to it, interpolated in log f. NaN: no crossing.
double f_3db_hz(const std::vector<BodePoint>& pts) {
  const BodePoint& low = pts.front();
  const double half_power_db = -10 * std::log10(2.0);
  for (size_t k = 0; k + 1 < pts.size(); ++k) {
    const double g0 = 20 * std::log10(pts[k].gain_phys / low.gain_phys), g1 = 20 * std::log10(pts[k + 1].gain_phys / low.gain_phys);
    if (g0 >= half_power_db && g1 < half_power_db) {
      const double a = (half_power_db - g0) / (g1 - g0);
      return std::exp(std::log(pts[k].f_hz) + a * (std::log(pts[k + 1].f_hz) - std::log(pts[k].f_hz)));
    }
  }
  return kNaN;
}

// The trial's own second-order response, identified from the measurement: the phase is −90° exactly
// at f0 whatever Q (interpolated linearly in log f, where phase + 90° is odd in log(f/f0)), and there
// |H| = Q. A chain built from toleranced parts differs from the nominal design by these; the residual
// against this identified response tells whether the chain is still a second-order low-pass.
struct SecondOrder {
  double f0_hz = kNaN, q = kNaN, max_error_to_100hz_db = kNaN;
};
SecondOrder identify_second_order(const std::vector<BodePoint>& pts) {
  SecondOrder id;
  const BodePoint& low = pts.front();
  for (size_t k = 0; k + 1 < pts.size(); ++k) {
    const double e0 = pts[k].phase_deg + 90, e1 = pts[k + 1].phase_deg + 90;
    if (e0 >= 0 && e1 < 0) {
      const double a = e0 / (e0 - e1);
      id.f0_hz = std::exp(std::log(pts[k].f_hz) + a * (std::log(pts[k + 1].f_hz) - std::log(pts[k].f_hz)));
      id.q = std::exp(std::log(pts[k].gain_phys) + a * (std::log(pts[k + 1].gain_phys) - std::log(pts[k].gain_phys))) / low.gain_phys;
      break;
    }
  }
  if (!std::isfinite(id.f0_hz)) return id;
  id.max_error_to_100hz_db = 0;
  const double scale = low.gain_elec / std::abs(lowpass_response(low.f_hz, id.f0_hz, id.q));
  for (const auto& p : pts) {
    if (p.f_hz > 100.0 + 1e-9) continue;
    const double model = scale * std::abs(lowpass_response(p.f_hz, id.f0_hz, id.q));
    id.max_error_to_100hz_db = std::max(id.max_error_to_100hz_db, std::abs(20 * std::log10(p.gain_elec / model)));
  }
  return id;
}

// One channel's Bode summary for characterization.json, its checks appended to s.checks.
json bode_channel_json(Study& s, size_t i) {
  const auto& c = s.all[i];
  const auto& pts = s.bode[i];
  json points = json::array();
  double max_err_db = 0, max_err_deg = 0;
  for (const auto& p : pts) {
    const double err_db = 20 * std::log10(p.gain_elec / (s.gain * p.expected_mag));
    const double err_deg = p.phase_deg - p.expected_phase_deg;
    if (p.f_hz <= 100.0 + 1e-9) max_err_db = std::max(max_err_db, std::abs(err_db));
    if (p.f_hz <= 100.0 + 1e-9) max_err_deg = std::max(max_err_deg, std::abs(err_deg));
    points.push_back({{"frequency_hz", p.f_hz},
                      {"gain_physical", p.gain_phys},
                      {"gain_electrical", p.gain_elec},
                      {"magnitude_error_db", err_db},
                      {"phase_deg", p.phase_deg},
                      {"expected_phase_deg", p.expected_phase_deg},
                      {"phase_error_deg", err_deg},
                      {"samples", p.samples}});
  }
  const BodePoint& low = pts.front();
  const double f3db = f_3db_hz(pts);
  double phase_fc = kNaN;
  for (const auto& p : pts) {
    if (std::abs(p.f_hz / s.fc - 1) < 1e-12) phase_fc = p.phase_deg;
  }
  const SecondOrder id = identify_second_order(pts);
  const double passband_expected = s.gain * low.expected_mag;
  s.checks.push_back(check("bode_f_3db", c.name, f3db, s.fc, 0.01, "relative", "Hz"));
  s.checks.push_back(check("bode_passband_gain_electrical", c.name, low.gain_elec, passband_expected, 0.001, "relative", "V/V"));
  s.checks.push_back(check("bode_phase_at_fc", c.name, phase_fc, -90.0, 1.0, "absolute", "deg"));
  s.checks.push_back(check("bode_analytic_response_to_100hz", c.name, max_err_db, 0.0, 0.05, "absolute", "dB"));
  s.checks.push_back(check("bode_identified_second_order_to_100hz", c.name, id.max_error_to_100hz_db, 0.0, 0.05, "absolute", "dB"));
  return {{"unit", c.unit},
          {"drive_amplitude", low.drive * c.display_scale},
          {"drive_amplitude_lsb", low.drive / c.lsb_unit},
          {"f_3db_hz", finite_or_null(f3db)},
          {"passband_frequency_hz", low.f_hz},
          {"passband_gain_physical", low.gain_phys},
          {"passband_gain_electrical", low.gain_elec},
          {"passband_gain_electrical_db", 20 * std::log10(low.gain_elec)},
          {"passband_gain_electrical_expected", passband_expected},
          {"phase_at_fc_deg", finite_or_null(phase_fc)},
          {"max_abs_magnitude_error_db", max_err_db},
          {"max_abs_phase_error_deg", max_err_deg},
          {"identified_f0_hz", finite_or_null(id.f0_hz)},
          {"identified_q", finite_or_null(id.q)},
          {"max_abs_magnitude_error_vs_identified_db", finite_or_null(id.max_error_to_100hz_db)},
          {"points", points}};
}

// ----- Static transfer -------------------------------------------------------------------------------

// A staircase across each selected channel's usable span (the others at rest): fills s.stairs.
void measure_static(Study& s) {
  const auto& all = s.all;
  s.stairs.assign(all.size(), {});
  const auto static_input = [&](size_t i, int k) {
    const auto& c = all[i];
    const double margin = 0.025 * (c.usable_hi_unit - c.usable_lo_unit);
    const double lo = c.usable_lo_unit + margin, hi = c.usable_hi_unit - margin;
    return lo + (hi - lo) * k / double(s.options.static_points - 1);
  };
  for (int k = 0; k < s.options.static_points; ++k) {
    const auto drive = [&](size_t i, double) {
      return std::find(s.selected.begin(), s.selected.end(), i) != s.selected.end() ? static_input(i, k) : all[i].rest_unit;
    };
    const auto samples = s.bench.run(drive, s.options.static_dwell_s, s.options.static_scan_period_ns, s.options.static_scan_period_ns);
    for (size_t i : s.selected) {
      const auto& c = all[i];
      std::vector<double> codes, decoded;
      for (const auto& sample : samples) {
        codes.push_back(sample.code[i]);
        decoded.push_back(c.conversion->code_to_unit(sample.code[i]));
      }
      const double x = static_input(i, k);
      s.stairs[i].push_back({x, mean_of(codes), c.conversion->unit_to_adc_v(x) / c.conversion->lsb_v(), mean_of(decoded),
                             sample_sd_of(decoded)});
    }
  }
}

// One channel's static summary (a least-squares line through the decoded means, the deviations from it),
// its deviations kept in s.static_deviation_pct and its checks appended to s.checks.
json static_channel_json(Study& s, size_t i) {
  const auto& c = s.all[i];
  const auto& pts = s.stairs[i];
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& p : pts) sx += p.input, sy += p.decoded_mean, sxx += p.input * p.input, sxy += p.input * p.decoded_mean;
  const auto n = static_cast<double>(pts.size());
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), intercept = (sy - slope * sx) / n;
  const double fs = pts.back().input - pts.front().input;
  double max_dev_pct = 0, max_err_lsb = 0;
  for (const auto& p : pts) {
    const double dev = 100 * (p.decoded_mean - (intercept + slope * p.input)) / fs;
    s.static_deviation_pct[i].push_back(dev);
    max_dev_pct = std::max(max_dev_pct, std::abs(dev));
    max_err_lsb = std::max(max_err_lsb, std::abs(p.decoded_mean - p.input) / c.lsb_unit);
  }
  // The analytic slope of this trial's sensor: (1 + γ) cos(tilt) in physical units.
  const double expected_slope = s.bench.sensed(i, c.rest_unit + 1.0) - s.bench.sensed(i, c.rest_unit);
  const double code_slope = (pts.back().mean_code - pts.front().mean_code) / fs;
  const double nominal_code_slope = 1.0 / c.lsb_unit;
  s.checks.push_back(check("static_linearity", c.name, max_dev_pct, 0.0, 0.1, "absolute", "% fs"));
  s.checks.push_back(check("static_slope", c.name, slope, expected_slope, 5e-4, "relative", "1"));
  return {{"unit", c.unit},
          {"input_min", pts.front().input * c.display_scale},
          {"input_max", pts.back().input * c.display_scale},
          {"full_scale", fs * c.display_scale},
          {"slope", slope},
          {"slope_expected", expected_slope},
          {"slope_nominal", 1.0},
          {"offset", intercept * c.display_scale},
          {"code_slope_per_unit_vs_nominal", code_slope / nominal_code_slope},
          {"linearity_max_deviation_pct_fs", max_dev_pct},
          {"max_abs_error_vs_input_lsb", max_err_lsb}};
}

// ----- The long static record: noise, resolution, Allan deviation ------------------------------------

// One channel of the static record: decoded values and their quantisation error (decoded − held), SI units.
struct StaticRecord {
  std::vector<double> y, qerr;
};

// One channel's noise figures from its static record, computed once for the noise and Allan summaries.
struct NoiseFigures {
  double e_r = 0, lsb = 0, q_rms = 0;  // configured noise, one code, the quantisation's RMS (SI input unit)
  bool dithered = false;               // noise enough to make the quantisation error uniform
  double noise_std = 0, qerr_std = 0;  // measured: the record's and its quantisation error's SD
  double expected_std = kNaN;          // hypot(e_r, q_rms) when dithered
};

NoiseFigures noise_figures(const Channel& c, const StaticRecord& r) {
  NoiseFigures f;
  f.e_r = c.spec->noise_rms_unit();
  f.lsb = c.lsb_unit;
  f.q_rms = f.lsb / std::sqrt(12.0);
  f.dithered = f.e_r >= kDitherMinLsb * f.lsb;
  f.noise_std = sample_sd_of(r.y);
  f.qerr_std = sample_sd_of(r.qerr);
  if (f.dithered) f.expected_std = std::hypot(f.e_r, f.q_rms);
  return f;
}

// The paper's resolution for a channel's kind (III.A), SI input unit and as the paper writes it; NaN: none.
std::pair<double, std::string> paper_resolution_of(const Channel& c) {
  if (c.spec->kind() == hil::v1::CHANNEL_KIND_GYROSCOPE) return {kPaperGyroResolutionDegS / kRadToDeg, "0.04 deg/s"};
  if (c.spec->kind() == hil::v1::CHANNEL_KIND_ACCELEROMETER) return {kPaperAccResolutionG * kStandardGravity_m_s2, "2e-4 g"};
  return {kNaN, ""};
}

// The averaging time at which the measured Allan deviation comes down to `level` (log-log interpolation); NaN: never.
double averaging_time_to(const std::vector<AllanRow>& rows, double level, double tau0_s) {
  if (!std::isfinite(level)) return kNaN;
  for (size_t k = 0; k + 1 < rows.size(); ++k) {
    if (rows[k].adev > level && rows[k + 1].adev <= level && rows[k + 1].adev > 0) {
      const double a = std::log(level / rows[k].adev) / std::log(rows[k + 1].adev / rows[k].adev);
      return std::exp(std::log(rows[k].tau) + a * std::log(rows[k + 1].tau / rows[k].tau));
    }
    if (k == 0 && rows[0].adev <= level && rows[0].adev > 0) return tau0_s;
  }
  return kNaN;
}

// The Allan curve of one channel (s.allan_rows[i]) and its white-noise level against the white line and
// against the exact expectation, as inverse-variance means over the τ window; NaN when no τ is in it.
struct AllanLevels {
  double white_ratio = kNaN, expected_ratio = kNaN;
  std::vector<double> qadev;
  json points = json::array();
};
AllanLevels allan_curve(Study& s, size_t i, const StaticRecord& r, const NoiseFigures& f, double tau0_s, double tau_lo_s,
                        double tau_hi_s) {
  const auto& c = s.all[i];
  const double e_r = f.e_r, q_rms = f.q_rms;
  const bool dithered = f.dithered;
  const auto adev = overlapping_allan_deviation(r.y, s.m_list);
  AllanLevels out;
  out.qadev = overlapping_allan_deviation(r.qerr, s.m_list);
  double log_ratio_sum = 0, log_ratio_full_sum = 0, weight_sum = 0;
  int ratio_count = 0;
  for (size_t k = 0; k < s.m_list.size(); ++k) {
    const double tau = static_cast<double>(s.m_list[k]) * tau0_s;
    const double white = e_r / std::sqrt(2 * tau * s.enbw_hz);
    const double quant_line = dithered ? q_rms / std::sqrt(static_cast<double>(s.m_list[k])) : 0.0;
    const double expected =
        std::sqrt(e_r * e_r * filtered_allan_variance(s.m_list[k], tau0_s, s.fc, s.q) + quant_line * quant_line);
    s.allan_rows[i].push_back({tau, adev[k], white, expected, out.qadev[k], quant_line});
    if (e_r > 0 && tau >= tau_lo_s && tau <= tau_hi_s && adev[k] > 0) {
      // Weighted by 1/τ: the variance of log σ_A grows as τ / record, so this is the inverse-variance mean.
      log_ratio_sum += std::log(adev[k] / white) / tau;
      log_ratio_full_sum += std::log(adev[k] / expected) / tau;
      weight_sum += 1 / tau;
      ++ratio_count;
    }
    const double scale = c.display_scale;
    out.points.push_back({{"tau_s", tau}, {"m", s.m_list[k]}, {"adev", adev[k] * scale}, {"white_line", white * scale},
                          {"expected", expected * scale}, {"quantization_error_adev", out.qadev[k] * scale}});
  }
  if (ratio_count) {
    out.white_ratio = std::exp(log_ratio_sum / weight_sum);
    out.expected_ratio = std::exp(log_ratio_full_sum / weight_sum);
  }
  return out;
}

// One channel's noise and resolution summary, the paper's figure beside it where it states one.
json noise_channel_json(const Study& s, size_t i, const StaticRecord& r, const NoiseFigures& f, double tau0_s) {
  const auto& c = s.all[i];
  const double e_r = f.e_r, lsb = f.lsb, q_rms = f.q_rms, noise_std = f.noise_std, qerr_std = f.qerr_std;
  const double expected_std = f.expected_std;
  const bool dithered = f.dithered;
  // Resolution: the smallest change the record distinguishes in one sample, the larger of one code and
  // the RMS noise (a change below one LSB is lost in one sample; below the noise, it is lost in it).
  const double resolution = std::max(lsb, noise_std);
  const double scale = c.display_scale;
  json n{{"unit", c.unit},
         {"samples", r.y.size()},
         {"sample_rate_hz", 1 / tau0_s},
         {"mean", mean_of(r.y) * scale},
         {"noise_rms", noise_std * scale},
         {"noise_rms_configured_e_r", e_r * scale},
         {"noise_rms_expected", finite_or_null(expected_std * scale)},
         {"lsb", lsb * scale},
         {"lsb_over_sqrt12", q_rms * scale},
         {"e_r_lsb", e_r / lsb},
         {"dithered", dithered},
         {"quantization_error_rms", qerr_std * scale},
         {"resolution", resolution * scale},
         {"resolution_limited_by", noise_std > lsb ? "noise" : "one LSB"},
         {"resolution_definition", "max(1 LSB, RMS noise of one sample of the static record)"}};
  const auto [paper_unit, paper_label] = paper_resolution_of(c);
  if (std::isfinite(paper_unit)) {
    // The averaging time that brings the Allan deviation down to the paper's resolution, measured and by
    // the white line's prediction e_r² / (2 ENBW r²).
    const double tau_paper_white = e_r > 0 ? e_r * e_r / (2 * s.enbw_hz * paper_unit * paper_unit) : kNaN;
    n["paper_resolution"] = paper_unit * scale;
    n["paper_resolution_text"] = paper_label;
    n["meets_paper_resolution"] = resolution <= paper_unit;
    n["averaging_time_to_paper_resolution_s"] = finite_or_null(averaging_time_to(s.allan_rows[i], paper_unit, tau0_s));
    n["averaging_time_to_paper_resolution_white_line_s"] = finite_or_null(tau_paper_white);
    if (c.spec->kind() == hil::v1::CHANNEL_KIND_ACCELEROMETER) {
      n["resolution_g"] = resolution / kStandardGravity_m_s2;
      n["lsb_g"] = lsb / kStandardGravity_m_s2;
      n["noise_rms_g"] = noise_std / kStandardGravity_m_s2;
    }
  }
  return n;
}

// The long static record: fills result["noise"] and result["allan"], with their checks.
void measure_noise_and_allan(Study& s, json& result) {
  const auto& all = s.all;
  const auto rest = [&](size_t i, double) { return all[i].rest_unit; };
  const auto record = s.bench.run(rest, s.options.allan_duration_s, s.options.static_scan_period_ns, s.options.static_scan_period_ns);
  const double tau0_s = static_cast<double>(s.options.static_scan_period_ns) * 1e-9;
  for (int64_t m = 1; 9 * m <= static_cast<int64_t>(record.size()); m *= 2) s.m_list.push_back(m);
  // τ window of the white-noise check: well beyond the filter's time constant 2Q/w0 (16 ms at 14 Hz, so
  // from 0.32 s), and with at least 50 independent averages in the record.
  const double filter_time_constant_s = 2 * s.q / (2 * kPi * s.fc);
  const double tau_lo_s = 20 * filter_time_constant_s, tau_hi_s = s.options.allan_duration_s / 50;
  s.allan_rows.assign(all.size(), {});
  s.paper_resolution.assign(all.size(), kNaN);
  json noise_json = json::object(), allan_json = json::object();
  for (size_t i : s.selected) {
    const auto& c = all[i];
    StaticRecord r;
    for (const auto& sample : record) {
      r.y.push_back(c.conversion->code_to_unit(sample.code[i]));
      r.qerr.push_back(r.y.back() - c.conversion->adc_v_to_unit(sample.held_v[i]));
    }
    s.paper_resolution[i] = paper_resolution_of(c).first;
    const NoiseFigures f = noise_figures(c, r);
    const double e_r = f.e_r, q_rms = f.q_rms, qerr_std = f.qerr_std, scale = c.display_scale;
    const AllanLevels levels = allan_curve(s, i, r, f, tau0_s, tau_lo_s, tau_hi_s);
    noise_json[c.name] = noise_channel_json(s, i, r, f, tau0_s);
    allan_json[c.name] = {{"unit", c.unit},
                          {"tau0_s", tau0_s},
                          {"record_s", s.options.allan_duration_s},
                          {"white_noise_tau_window_s", {tau_lo_s, tau_hi_s}},
                          {"white_noise_ratio", finite_or_null(levels.white_ratio)},
                          {"expected_ratio", finite_or_null(levels.expected_ratio)},
                          {"recovered_e_r", finite_or_null(levels.white_ratio * e_r * scale)},
                          {"configured_e_r", e_r * scale},
                          {"quantization_error_rms_over_lsb_sqrt12", qerr_std / q_rms},
                          {"quantization_error_adev_tau0_over_lsb_sqrt12", levels.qadev.empty() ? 0.0 : levels.qadev[0] / q_rms},
                          {"points", levels.points}};
    // A record shorter than 50 × 0.32 s has no τ in the window: the level is then reported as null, unchecked.
    if (e_r > 0 && std::isfinite(levels.white_ratio)) {
      s.checks.push_back(check("allan_white_noise_recovered", c.name, levels.white_ratio, 1.0, 0.10, "relative", "1"));
    }
    if (f.dithered) {
      s.checks.push_back(check("quantization_floor_12bit_rms", c.name, qerr_std, q_rms, 0.10, "relative", c.unit_tag));
      s.checks.push_back(check("noise_rms_vs_expected", c.name, f.noise_std, f.expected_std, 0.10, "relative", c.unit_tag));
    }
  }
  result["noise"] = noise_json;
  result["allan"] = allan_json;
}

// ----- Files -----------------------------------------------------------------------------------------

// bode.csv, static.csv, noise.csv, allan.csv and characterization.json in `dir`.
void write_tables(const Study& s, const json& result, const std::filesystem::path& dir) {
  const auto& all = s.all;
  const auto& selected = s.selected;
  const auto& bode = s.bode;
  const auto& stairs = s.stairs;
  const auto& static_deviation_pct = s.static_deviation_pct;
  const auto& allan_rows = s.allan_rows;
  const auto& m_list = s.m_list;
  const json& noise_json = result["noise"];
  const double gain = s.gain;
  {
    CsvWriter csv(dir / "bode.csv", {"channel", "unit", "frequency_hz", "drive_amplitude", "output_amplitude", "gain_physical",
                                   "gain_electrical", "gain_electrical_db", "expected_gain_electrical_db", "magnitude_error_db",
                                   "phase_deg", "expected_phase_deg", "phase_error_deg", "samples"});
    for (size_t i : selected) {
      for (const auto& p : bode[i]) {
        const double expected_db = 20 * std::log10(gain * p.expected_mag);
        csv.add(all[i].name).add(all[i].unit_tag).add(p.f_hz).add(p.drive * all[i].display_scale)
            .add(p.amplitude * all[i].display_scale).add(p.gain_phys).add(p.gain_elec).add(20 * std::log10(p.gain_elec))
            .add(expected_db).add(20 * std::log10(p.gain_elec) - expected_db).add(p.phase_deg).add(p.expected_phase_deg)
            .add(p.phase_deg - p.expected_phase_deg).add(static_cast<double>(p.samples));
        csv.end_row();
      }
    }
    csv.close();
  }
  {
    CsvWriter csv(dir / "static.csv", {"channel", "unit", "input", "mean_code", "nominal_code", "decoded_mean", "decoded_std",
                                     "deviation_from_fit_pct_fs", "error_vs_input_lsb"});
    for (size_t i : selected) {
      const auto& c = all[i];
      for (size_t k = 0; k < stairs[i].size(); ++k) {
        const auto& p = stairs[i][k];
        csv.add(c.name).add(c.unit_tag).add(p.input * c.display_scale).add(p.mean_code).add(p.expected_code)
            .add(p.decoded_mean * c.display_scale).add(p.decoded_std * c.display_scale).add(static_deviation_pct[i][k])
            .add((p.decoded_mean - p.input) / c.lsb_unit);
        csv.end_row();
      }
    }
    csv.close();
  }
  {
    CsvWriter csv(dir / "noise.csv", {"channel", "unit", "samples", "mean", "noise_rms", "noise_rms_configured_e_r", "noise_rms_expected",
                                    "lsb", "lsb_over_sqrt12", "quantization_error_rms", "resolution", "paper_resolution",
                                    "meets_paper_resolution", "averaging_time_to_paper_resolution_s"});
    for (size_t i : selected) {
      const auto& n = noise_json[all[i].name];
      const auto num = [&](const char* key) { return n.contains(key) && n[key].is_number() ? n[key].get<double>() : std::nan(""); };
      csv.add(all[i].name).add(all[i].unit_tag).add(num("samples")).add(num("mean")).add(num("noise_rms"))
          .add(num("noise_rms_configured_e_r")).add(num("noise_rms_expected")).add(num("lsb")).add(num("lsb_over_sqrt12"))
          .add(num("quantization_error_rms")).add(num("resolution")).add(num("paper_resolution"))
          .add(n.contains("meets_paper_resolution") ? (n["meets_paper_resolution"].get<bool>() ? "true" : "false") : "")
          .add(num("averaging_time_to_paper_resolution_s"));
      csv.end_row();
    }
    csv.close();
  }
  {
    CsvWriter csv(dir / "allan.csv", {"channel", "unit", "tau_s", "m", "adev", "white_line", "expected", "quantization_error_adev",
                                    "quantization_line"});
    for (size_t i : selected) {
      for (size_t k = 0; k < allan_rows[i].size(); ++k) {
        const auto& r = allan_rows[i][k];
        const double s = all[i].display_scale;
        csv.add(all[i].name).add(all[i].unit_tag).add(r.tau).add(static_cast<double>(m_list[k])).add(r.adev * s)
            .add(r.white * s).add(r.expected * s).add(r.quant_adev * s).add(r.quant_line * s);
        csv.end_row();
      }
    }
    csv.close();
  }
  write_file(dir / "characterization.json", result.dump(2) + "\n");
}

// bode.svg and .png (a PNG that cannot be made is a warning's text): measured against the analytic response, and the errors.
std::optional<std::string> plot_bode(const Study& s, const std::filesystem::path& dir, const std::filesystem::path& rsvg) {
  const auto& all = s.all;
  const auto& selected = s.selected;
  const double fc = s.fc, q = s.q, gain = s.gain;
  const auto& frequencies = s.frequencies;
  const auto& bode = s.bode;
  XyPanel mag{"magnitude, sensor volts to ADC volts [dB]: measured (dots), 20 log10(G |H|) (line)", "frequency [Hz]", true, false, {}};
  XyPanel phase{"phase [deg]: measured (dots), arg H (line)", "frequency [Hz]", true, false, {}};
  XyPanel mag_err{"magnitude error against G |H| [dB]", "frequency [Hz]", true, false, {}};
  XyPanel phase_err{"phase error against arg H [deg]", "frequency [Hz]", true, false, {}};
  XySeries analytic_mag{"analytic", "#000", {}, {}, false, true}, analytic_phase{"analytic", "#000", {}, {}, false, true};
  for (double f = frequencies.front(); f <= frequencies.back() * 1.0001; f *= 1.02) {
    const auto h = lowpass_response(f, fc, q);
    analytic_mag.x.push_back(f), analytic_mag.y.push_back(20 * std::log10(gain * std::abs(h)));
    analytic_phase.x.push_back(f), analytic_phase.y.push_back(std::arg(h) * kRadToDeg);
  }
  mag.series.push_back(analytic_mag);
  phase.series.push_back(analytic_phase);
  for (size_t n = 0; n < selected.size(); ++n) {
    const size_t i = selected[n];
    XySeries m{all[i].name, kColours[n % 7], {}, {}, true, false}, p = m, me = m, pe = m;
    me.markers = pe.markers = false;
    for (const auto& b : bode[i]) {
      m.x.push_back(b.f_hz), m.y.push_back(20 * std::log10(b.gain_elec));
      p.x.push_back(b.f_hz), p.y.push_back(b.phase_deg);
      me.x.push_back(b.f_hz), me.y.push_back(20 * std::log10(b.gain_elec / (gain * b.expected_mag)));
      pe.x.push_back(b.f_hz), pe.y.push_back(b.phase_deg - b.expected_phase_deg);
    }
    mag.series.push_back(m), phase.series.push_back(p), mag_err.series.push_back(me), phase_err.series.push_back(pe);
  }
  write_xy_svg(dir / "bode.svg", "Bode response of the chains, profile " + s.profile.name(), {mag, phase, mag_err, phase_err});
  return svg_to_png_or_warning(rsvg, dir / "bode.svg", dir / "bode.png");
}

// static.svg and .png: the staircase's deviations from its line and from the input.
std::optional<std::string> plot_static(const Study& s, const std::filesystem::path& dir, const std::filesystem::path& rsvg) {
  const auto& all = s.all;
  const auto& selected = s.selected;
  const auto& stairs = s.stairs;
  const auto& static_deviation_pct = s.static_deviation_pct;
  XyPanel dev{"static transfer: deviation of the decoded mean from its straight-line fit [% fs]", "input [% of the staircase span]",
              false, false, {}};
  XyPanel err{"static transfer: decoded mean - input [LSB]", "input [% of the staircase span]", false, false, {}};
  for (size_t n = 0; n < selected.size(); ++n) {
    const size_t i = selected[n];
    XySeries d{all[i].name, kColours[n % 7], {}, {}, false, false}, e = d;
    const auto& pts = stairs[i];
    const double span = pts.back().input - pts.front().input;
    for (size_t k = 0; k < pts.size(); ++k) {
      const double x = 100 * (pts[k].input - pts.front().input) / span;
      d.x.push_back(x), d.y.push_back(static_deviation_pct[i][k]);
      e.x.push_back(x), e.y.push_back((pts[k].decoded_mean - pts[k].input) / all[i].lsb_unit);
    }
    dev.series.push_back(d), err.series.push_back(e);
  }
  write_xy_svg(dir / "static.svg", "Static transfer, profile " + s.profile.name(), {dev, err});
  return svg_to_png_or_warning(rsvg, dir / "static.svg", dir / "static.png");
}

// allan.svg and .png: per channel the measured Allan deviation, its expectations, one LSB and the paper's figure.
std::optional<std::string> plot_allan(const Study& s, const std::filesystem::path& dir, const std::filesystem::path& rsvg) {
  const auto& all = s.all;
  const auto& allan_rows = s.allan_rows;
  const auto& paper_resolution = s.paper_resolution;
  std::vector<XyPanel> panels;
  for (size_t i : s.selected) {
    const auto& c = all[i];
    const bool constant = std::all_of(allan_rows[i].begin(), allan_rows[i].end(), [](const AllanRow& r) { return r.adev == 0; });
    XyPanel p{c.name + ": overlapping Allan deviation [" + c.unit + "]" +
                  (constant ? ": a constant code (no noise to dither the quantiser), 0 at every tau" : ""),
              "averaging time tau [s]", true, true, {}};
    XySeries meas{"measured", "#1f77b4", {}, {}, true, false}, white{"white line e_r/sqrt(2 tau ENBW)", "#000", {}, {}, false, true},
        expected{"expected (filter + quantisation)", "#2ca02c", {}, {}, false, false},
        quant{"quantisation error", "#d62728", {}, {}, true, false}, lsb{"1 LSB", "#888", {}, {}, false, true},
        paper{"paper III.A resolution", "#9467bd", {}, {}, false, true};
    for (const auto& r : allan_rows[i]) {
      meas.x.push_back(r.tau), meas.y.push_back(r.adev * c.display_scale);
      white.x.push_back(r.tau), white.y.push_back(r.white * c.display_scale);
      expected.x.push_back(r.tau), expected.y.push_back(r.expected * c.display_scale);
      quant.x.push_back(r.tau), quant.y.push_back(r.quant_adev * c.display_scale);
    }
    if (!allan_rows[i].empty()) {
      lsb.x = {allan_rows[i].front().tau, allan_rows[i].back().tau};
      lsb.y = {c.lsb_unit * c.display_scale, c.lsb_unit * c.display_scale};
      if (std::isfinite(paper_resolution[i])) {
        paper.x = lsb.x;
        paper.y = {paper_resolution[i] * c.display_scale, paper_resolution[i] * c.display_scale};
      }
    }
    p.series = {meas, expected, quant, lsb};
    if (c.spec->noise_rms_unit() > 0) p.series.insert(p.series.begin() + 1, white);
    if (!paper.x.empty()) p.series.push_back(paper);
    panels.push_back(std::move(p));
  }
  write_xy_svg(dir / "allan.svg", "Allan deviation of a " + svg_number(s.options.allan_duration_s) + " s static record, profile " +
                                      s.profile.name(), panels);
  return svg_to_png_or_warning(rsvg, dir / "allan.svg", dir / "allan.png");
}

}  // namespace

json characterize(const hil::v1::DeviceProfile& profile, const CharacterizeOptions& options) {
  check_options(options);
  Study s(profile, options);
  s.selected = select_channels(s.all, options.channels);
  s.frequencies = sweep_frequencies(options, s.fc);
  std::filesystem::path rsvg;
  if (!options.out_dir.empty()) rsvg = require_rsvg_convert();  // fail before minutes of work, not after

  json result;
  result["profile"] = profile.name();
  result["seed"] = options.seed;
  json channel_names = json::array();
  for (size_t i : s.selected) channel_names.push_back(s.all[i].name);
  result["channels"] = channel_names;
  result["model"] = model_json(s);

  measure_bode(s);
  json bode_json = json::object();
  for (size_t i : s.selected) bode_json[s.all[i].name] = bode_channel_json(s, i);
  result["bode"] = bode_json;

  measure_static(s);
  s.static_deviation_pct.assign(s.all.size(), {});
  json static_json = json::object();
  for (size_t i : s.selected) static_json[s.all[i].name] = static_channel_json(s, i);
  result["static"] = static_json;

  measure_noise_and_allan(s, result);
  bool all_pass = true;
  for (const auto& ch : s.checks) all_pass = all_pass && ch["pass"].get<bool>();
  result["checks"] = s.checks;
  result["all_checks_pass"] = all_pass;

  if (options.out_dir.empty()) return result;
  // Plots first: one that cannot be made is a warning in characterization.json, not a failure.
  json warnings = json::array();
  for (const auto& plot : {plot_bode, plot_static, plot_allan}) {
    if (const auto warning = plot(s, options.out_dir, rsvg)) warnings.push_back(*warning);
  }
  if (!warnings.empty()) result["warnings"] = warnings;
  write_tables(s, result, options.out_dir);
  return result;
}

namespace {
// Pads to `width` columns, counting UTF-8 code points (the units have ² and °).
std::string pad_right(const std::string& text, size_t width) {
  size_t columns = 0;
  for (unsigned char ch : text) columns += (ch & 0xC0) != 0x80;
  return text + std::string(columns < width ? width - columns : 0, ' ');
}
}  // namespace

std::string characterization_table(const json& r) {
  std::ostringstream s;
  s << "profile " << r["profile"].get<std::string>() << "  seed " << r["seed"].get<uint64_t>() << "  G = "
    << r["model"]["amplifier_gain"].get<double>() << " (" << std::setprecision(4) << r["model"]["amplifier_gain_db"].get<double>()
    << " dB)  fc = " << r["model"]["filter_cutoff_hz"].get<double>() << " Hz  ENBW = " << r["model"]["enbw_hz"].get<double>()
    << " Hz\n\n";
  if (r.contains("warnings")) {
    for (const auto& w : r["warnings"]) s << "warning: " << w.get<std::string>() << "\n";
  }
  const auto num = [](const json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
  };
  const auto cell = [&](double v, int width, int precision) {
    std::ostringstream c;
    if (std::isfinite(v)) c << std::setprecision(precision) << v;
    else c << "-";
    std::string text = c.str();
    if (static_cast<int>(text.size()) < width) text.insert(0, static_cast<size_t>(width - static_cast<int>(text.size())), ' ');
    return text;
  };
  s << "channel unit     f-3dB Hz  passband dB  phase@fc  max|dB err|  lin %fs     noise rms       lsb  resolution     paper  allan/white\n";
  for (const auto& name_json : r["channels"]) {
    const auto name = name_json.get<std::string>();
    const auto& b = r["bode"][name];
    const auto& st = r["static"][name];
    const auto& n = r["noise"][name];
    const auto& a = r["allan"][name];
    s << pad_right(name, 8) << pad_right(n["unit"].get<std::string>(), 8)
      << cell(num(b, "f_3db_hz"), 10, 6) << cell(num(b, "passband_gain_electrical_db"), 13, 6) << cell(num(b, "phase_at_fc_deg"), 10, 5)
      << cell(num(b, "max_abs_magnitude_error_db"), 13, 2) << cell(num(st, "linearity_max_deviation_pct_fs"), 9, 2)
      << cell(num(n, "noise_rms"), 14, 3) << cell(num(n, "lsb"), 10, 3) << cell(num(n, "resolution"), 12, 3)
      << cell(num(n, "paper_resolution"), 10, 3) << cell(num(a, "white_noise_ratio"), 13, 4) << "\n";
  }
  int passed = 0, total = 0;
  std::string failed;
  for (const auto& c : r["checks"]) {
    ++total;
    if (c["pass"].get<bool>()) ++passed;
    else failed += "  " + c["name"].get<std::string>() + " " + c["channel"].get<std::string>() + "\n";
  }
  s << "\nchecks: " << passed << " of " << total << " pass";
  if (!failed.empty()) s << "; failing:\n" << failed;
  else s << "\n";
  s << "(resolution = max(1 LSB, RMS noise of one sample); paper III.A: 0.04 deg/s, 2e-4 g = 1.96e-3 m/s²)\n";
  return s.str();
}

}  // namespace hil::harness
