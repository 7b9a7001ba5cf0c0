#include "hil/rig/recorded_motion.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

namespace hil::rig {

namespace {

constexpr std::array<const char*, 8> kColumns = {"t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"};
// A recording must start and end at rest: the rig holds the pose before and after it.
constexpr double kRestSpeed_m_s = 0.01;
constexpr double kRestRate_rad_s = 0.01;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(trim(f));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

void check_header(const std::filesystem::path& file, int line, const std::vector<std::string>& fields) {
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    if (c >= fields.size() || fields[c] != kColumns[c]) {
      throw RecordingError(file, line, static_cast<int>(c + 1),
                           std::string("expected column '") + kColumns[c] +
                               "' (header: t_s,x_m,y_m,z_m,qw,qx,qy,qz), got '" + (c < fields.size() ? fields[c] : "") + "'");
    }
  }
  if (fields.size() > kColumns.size()) {
    throw RecordingError(file, line, static_cast<int>(kColumns.size() + 1), "unexpected column '" + fields[kColumns.size()] + "'");
  }
}

std::array<double, 8> parse_row(const std::filesystem::path& file, int line, const std::vector<std::string>& fields) {
  std::array<double, 8> v{};
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    const int col = static_cast<int>(c + 1);
    if (c >= fields.size()) throw RecordingError(file, line, col, std::string("missing ") + kColumns[c] + " (8 columns expected)");
    const std::string& f = fields[c];
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v[c]);
    if (f.empty() || ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v[c])) {
      throw RecordingError(file, line, col, std::string(kColumns[c]) + ": '" + f + "' is not a finite number");
    }
  }
  if (fields.size() > kColumns.size()) throw RecordingError(file, line, 9, "more than 8 columns");
  return v;
}

// Appends one parsed row, checking the time order and the quaternion's norm.
void add_sample(const std::filesystem::path& file, int line, const std::array<double, 8>& v, Recording& r) {
  if (!r.t_s.empty() && !(v[0] > r.t_s.back())) {
    throw RecordingError(file, line, 1, "t_s: " + std::to_string(v[0]) + " does not follow " + std::to_string(r.t_s.back()) +
                                            " (times must be strictly increasing)");
  }
  Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
  if (std::abs(q.norm() - 1.0) > kRecordingNormTolerance) {
    throw RecordingError(file, line, 5, "quaternion norm " + std::to_string(q.norm()) + " is not within " +
                                            std::to_string(kRecordingNormTolerance) + " of 1");
  }
  r.t_s.push_back(v[0]);
  r.position_m.emplace_back(v[1], v[2], v[3]);
  r.orientation.push_back(q.normalized());
}

double mean_spacing(const std::vector<double>& t) { return (t.back() - t.front()) / static_cast<double>(t.size() - 1); }

}  // namespace

RecordingError::RecordingError(const std::filesystem::path& file, int line, int column, const std::string& message)
    : std::runtime_error(file.string() + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message),
      line_(line), column_(column) {}

Recording read_recording_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw RecordingError(file, 0, 0, "cannot read");
  Recording r;
  std::string text;
  int line = 0, header_line = 0, last_line = 0;
  while (std::getline(in, text)) {
    ++line;
    const std::string t = trim(text);
    if (t.empty() || t.front() == '#') continue;
    if (header_line == 0) {
      header_line = line;
      check_header(file, line, split_fields(t));
      continue;
    }
    add_sample(file, line, parse_row(file, line, split_fields(t)), r);
    last_line = line;
  }
  if (header_line == 0) throw RecordingError(file, line, 1, "no header row (t_s,x_m,y_m,z_m,qw,qx,qy,qz)");
  if (r.t_s.size() < kMinRecordingSamples) {
    throw RecordingError(file, std::max(last_line, header_line), 1, std::to_string(r.t_s.size()) + " samples, at least " +
                                                                         std::to_string(kMinRecordingSamples) + " needed");
  }
  return r;
}

void set_recording(const Recording& r, double smoothing_hz, hil::v1::MotionLaw& law) {
  law.set_kind(hil::v1::MOTION_KIND_RECORDED);
  law.clear_recorded_t_s();
  law.clear_recorded_position_m();
  law.clear_recorded_orientation_wxyz();
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    law.add_recorded_t_s(r.t_s[i]);
    for (int k = 0; k < 3; ++k) law.add_recorded_position_m(r.position_m[i][k]);
    const auto& q = r.orientation[i];
    for (const double c : {q.w(), q.x(), q.y(), q.z()}) law.add_recorded_orientation_wxyz(c);
  }
  law.set_recorded_smoothing_hz(smoothing_hz);
}

Recording recording_of(const hil::v1::MotionLaw& law) {
  const auto n = static_cast<std::size_t>(law.recorded_t_s_size());
  if (n < kMinRecordingSamples) throw std::invalid_argument("motion.file: at least 4 samples needed");
  if (law.recorded_position_m_size() != static_cast<int>(3 * n) || law.recorded_orientation_wxyz_size() != static_cast<int>(4 * n)) {
    throw std::invalid_argument("motion.file: positions and orientations do not match the sample times");
  }
  Recording r;
  for (std::size_t i = 0; i < n; ++i) {
    const int k = static_cast<int>(i);
    r.t_s.push_back(law.recorded_t_s(k));
    if (i > 0 && !(r.t_s[i] > r.t_s[i - 1])) throw std::invalid_argument("motion.file: times must be strictly increasing");
    r.position_m.emplace_back(law.recorded_position_m(3 * k), law.recorded_position_m(3 * k + 1), law.recorded_position_m(3 * k + 2));
    Eigen::Quaterniond q(law.recorded_orientation_wxyz(4 * k), law.recorded_orientation_wxyz(4 * k + 1),
                         law.recorded_orientation_wxyz(4 * k + 2), law.recorded_orientation_wxyz(4 * k + 3));
    if (!(std::abs(q.norm() - 1.0) <= kRecordingNormTolerance)) throw std::invalid_argument("motion.file: a quaternion is not unit");
    r.orientation.push_back(q.normalized());
  }
  return r;
}

// ---------------------------------------------------------------------------------------------------
// The smoothing spline (Reinsch's algorithm, Green & Silverman 1994, 2.3): the second derivatives γ at
// the interior knots solve (R + λ QᵀQ) γ = Qᵀ y, then the knot values are g = y - λ Q γ.

struct SmoothingSpline::Solver {
  Eigen::SparseMatrix<double> q;  // n x (n - 2)
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
};

SmoothingSpline::SmoothingSpline(std::vector<double> t_s, double smoothing_hz) : t_(std::move(t_s)) {
  const std::size_t n = t_.size();
  if (n < kMinRecordingSamples) throw std::invalid_argument("motion.file: at least 4 samples needed");
  const double h_mean = mean_spacing(t_);
  if (!(smoothing_hz > 0.0) || !(smoothing_hz <= 0.5 / h_mean)) {
    throw std::invalid_argument("motion.smoothing_hz: must be in (0, " + std::to_string(0.5 / h_mean) +
                                "] (half the recording's mean rate)");
  }
  lambda_ = 1.0 / (h_mean * std::pow(2.0 * std::numbers::pi * smoothing_hz, 4));
  const auto m = static_cast<int>(n - 2);
  std::vector<Eigen::Triplet<double>> qt, rt;
  for (int j = 0; j < m; ++j) {
    const double h0 = t_[j + 1] - t_[j], h1 = t_[j + 2] - t_[j + 1];
    qt.emplace_back(j, j, 1.0 / h0);
    qt.emplace_back(j + 1, j, -1.0 / h0 - 1.0 / h1);
    qt.emplace_back(j + 2, j, 1.0 / h1);
    rt.emplace_back(j, j, (h0 + h1) / 3.0);
    if (j + 1 < m) {
      rt.emplace_back(j, j + 1, h1 / 6.0);
      rt.emplace_back(j + 1, j, h1 / 6.0);
    }
  }
  solver_ = std::make_shared<Solver>();
  solver_->q.resize(static_cast<int>(n), m);
  solver_->q.setFromTriplets(qt.begin(), qt.end());
  Eigen::SparseMatrix<double> r(m, m);
  r.setFromTriplets(rt.begin(), rt.end());
  const Eigen::SparseMatrix<double> a = r + lambda_ * Eigen::SparseMatrix<double>(solver_->q.transpose() * solver_->q);
  solver_->ldlt.compute(a);
  if (solver_->ldlt.info() != Eigen::Success) throw std::invalid_argument("motion.file: the smoother is singular for these times");
}

void SmoothingSpline::fit(std::size_t channel, const std::vector<double>& y) {
  if (fits_.size() <= channel) fits_.resize(channel + 1);
  const Eigen::Map<const Eigen::VectorXd> yv(y.data(), static_cast<Eigen::Index>(y.size()));
  const Eigen::VectorXd gamma = solver_->ldlt.solve(solver_->q.transpose() * yv);
  const Eigen::VectorXd g = yv - lambda_ * (solver_->q * gamma);
  Fit& f = fits_[channel];
  f.value.assign(g.data(), g.data() + g.size());
  f.second.assign(y.size(), 0.0);  // natural ends
  std::copy(gamma.data(), gamma.data() + gamma.size(), f.second.begin() + 1);
}

ShapeSample SmoothingSpline::at(std::size_t channel, double t) const {
  const Fit& f = fits_.at(channel);
  t = std::clamp(t, t_.front(), t_.back());
  const auto it = std::upper_bound(t_.begin(), t_.end() - 1, t);
  const std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - t_.begin(), 1)) - 1;
  const double h = t_[i + 1] - t_[i];
  const double a = (t_[i + 1] - t) / h, b = (t - t_[i]) / h;
  const double g0 = f.value[i], g1 = f.value[i + 1], c0 = f.second[i], c1 = f.second[i + 1];
  ShapeSample s;
  s.value = a * g0 + b * g1 + ((a * a * a - a) * c0 + (b * b * b - b) * c1) * h * h / 6.0;
  s.d1 = (g1 - g0) / h - (3.0 * a * a - 1.0) / 6.0 * h * c0 + (3.0 * b * b - 1.0) / 6.0 * h * c1;
  s.d2 = a * c0 + b * c1;
  return s;
}

NoiseGains noise_gains(const SmoothingSpline& spline) {
  // The smoother is linear: the variance of its output per unit input variance is the energy of its
  // impulse response; averaged over the time between samples it is (1/h) ∫ r(t)² dt.
  const auto& t = spline.times();
  const std::size_t n = t.size(), j = n / 2;
  SmoothingSpline impulse = spline;
  std::vector<double> y(n, 0.0);
  y[j] = 1.0;
  impulse.fit(0, y);
  constexpr int kPerInterval = 16;
  double e1 = 0, e2 = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = t[i + 1] - t[i];
    for (int k = 0; k < kPerInterval; ++k) {
      const ShapeSample s = impulse.at(0, t[i] + (k + 0.5) * h / kPerInterval);
      e1 += s.d1 * s.d1 * h / kPerInterval;
      e2 += s.d2 * s.d2 * h / kPerInterval;
    }
  }
  const double h_local = 0.5 * (t[std::min(j + 1, n - 1)] - t[j - 1]);
  return {std::sqrt(e1 / h_local), std::sqrt(e2 / h_local)};
}

// ---------------------------------------------------------------------------------------------------

RecordedMotion::RecordedMotion(const hil::v1::MotionLaw& law, double gravity_m_s2)
    : spline_(recording_of(law).t_s, law.recorded_smoothing_hz()),
      start_s_(law.start_time_s()),
      gravity_m_s2_(0.0, 0.0, -gravity_m_s2) {
  const Recording r = recording_of(law);
  t0_ = r.t_s.front();
  t1_ = r.t_s.back();
  std::vector<std::vector<double>> channels(7, std::vector<double>(r.t_s.size()));
  Eigen::Quaterniond previous = r.orientation.front();
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    for (int k = 0; k < 3; ++k) channels[k][i] = r.position_m[i][k];
    // q and -q are the same rotation: pick the sign nearest the previous sample, so the components are smooth.
    Eigen::Quaterniond q = r.orientation[i];
    if (q.dot(previous) < 0) q.coeffs() = -q.coeffs();
    previous = q;
    channels[3][i] = q.w();
    channels[4][i] = q.x();
    channels[5][i] = q.y();
    channels[6][i] = q.z();
  }
  for (std::size_t c = 0; c < channels.size(); ++c) spline_.fit(c, channels[c]);
  require_rest(t0_, "start");
  require_rest(t1_, "end");
}

void RecordedMotion::require_rest(double tau, const char* which) const {
  const Kinematics k = smoothed(tau);
  if (k.velocity_m_s.norm() > kRestSpeed_m_s || k.angular_velocity_rad_s.norm() > kRestRate_rad_s) {
    throw std::invalid_argument(std::string("motion.file: the recording does not ") + which + " at rest (smoothed speed " +
                                std::to_string(k.velocity_m_s.norm()) + " m/s, rate " +
                                std::to_string(k.angular_velocity_rad_s.norm()) +
                                " rad/s at t_s = " + std::to_string(tau) + "; at most 0.01 each): add still samples");
  }
}

Kinematics RecordedMotion::smoothed(double tau) const {
  Kinematics k;
  ShapeSample p[3], q[4];
  for (int c = 0; c < 3; ++c) p[c] = spline_.at(c, tau);
  for (int c = 0; c < 4; ++c) q[c] = spline_.at(3 + c, tau);
  k.position_m = {p[0].value, p[1].value, p[2].value};
  k.velocity_m_s = {p[0].d1, p[1].d1, p[2].d1};
  k.acceleration_m_s2 = {p[0].d2, p[1].d2, p[2].d2};
  // The smoothed components u need not be unit: q = u/|u|, and ω = 2 vec(u* u̇)/|u|² (the radial part of
  // u̇ only adds to the scalar part), α = dω/dt.
  const Eigen::Quaterniond u(q[0].value, q[1].value, q[2].value, q[3].value);
  const Eigen::Quaterniond du(q[0].d1, q[1].d1, q[2].d1, q[3].d1), ddu(q[0].d2, q[1].d2, q[2].d2, q[3].d2);
  const double n2 = u.squaredNorm(), dn2 = 2.0 * u.coeffs().dot(du.coeffs());
  const Eigen::Vector3d w_raw = (u.conjugate() * du).vec();
  k.orientation = u.normalized();
  k.angular_velocity_rad_s = 2.0 * w_raw / n2;
  k.angular_acceleration_rad_s2 = 2.0 * (u.conjugate() * ddu).vec() / n2 - 2.0 * dn2 * w_raw / (n2 * n2);
  k.specific_force_m_s2 = specific_force(k.orientation, k.acceleration_m_s2, gravity_m_s2_);
  return k;
}

Kinematics RecordedMotion::at(double t_s) const {
  const double tau = t_s - start_s_ + t0_;
  if (tau > t0_ && tau < t1_) return smoothed(tau);
  Kinematics k = smoothed(tau <= t0_ ? t0_ : t1_);  // still, at the end's pose
  k.velocity_m_s.setZero();
  k.acceleration_m_s2.setZero();
  k.angular_velocity_rad_s.setZero();
  k.angular_acceleration_rad_s2.setZero();
  k.specific_force_m_s2 = specific_force(k.orientation, k.acceleration_m_s2, gravity_m_s2_);
  return k;
}

}  // namespace hil::rig
