#include "hil/device/sensor_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "hil/device/rng.hpp"

namespace hil::device {

namespace {

Eigen::Vector3d nominal_axis(hil::v1::Axis axis) {
  switch (axis) {
    case hil::v1::AXIS_X: return Eigen::Vector3d::UnitX();
    case hil::v1::AXIS_Y: return Eigen::Vector3d::UnitY();
    case hil::v1::AXIS_Z: return Eigen::Vector3d::UnitZ();
    default: return Eigen::Vector3d::Zero();
  }
}

}  // namespace

SensorModel::SensorModel(const hil::v1::AnalogChannel& channel, std::uint64_t seed) : kind_(channel.kind()) {
  const std::string where = "channels." + channel.name() + ".";
  auto check = [&](double range, const char* field) {
    if (!(range >= 0.0) || !std::isfinite(range)) throw std::invalid_argument(where + field + ": must be >= 0");
  };
  check(channel.offset_range_unit(), "offset_range");
  check(channel.sensitivity_error_range(), "sensitivity_error_range");
  check(channel.misalignment_range_rad(), "misalignment_range");
  check(channel.thermal_offset_range_unit_per_c(), "thermal_offset_range");
  check(channel.cross_axis_range(), "cross_axis_range");
  check(channel.position_error_range_m(), "position_error_range");
  if (channel.position_m_size() != 0 && channel.position_m_size() != 3) {
    throw std::invalid_argument(where + "position_m: must be [x, y, z]");
  }
  if (channel.misalignment_range_rad() > 0.5) throw std::invalid_argument(where + "misalignment_range: must be <= 0.5 rad");

  const std::uint64_t stream = kSensorErrorStreamBase + channel.mux_input();
  Rng rng = Rng::for_stream(seed, stream);
  auto draw = [&rng](double range) { return range * (2.0 * rng.uniform() - 1.0); };
  // Always draw every source, in this order, so that changing one range does not shift the others.
  const double offset = draw(channel.offset_range_unit());
  const double gamma = draw(channel.sensitivity_error_range());
  const double tilt = draw(channel.misalignment_range_rad());
  const double tilt_direction = 2.0 * 3.14159265358979323846 * rng.uniform();
  const double e0 = draw(channel.thermal_offset_range_unit_per_c());
  const double k1 = draw(channel.cross_axis_range()), k2 = draw(channel.cross_axis_range());
  Eigen::Vector3d position_error;
  for (int i = 0; i < 3; ++i) position_error[i] = draw(channel.position_error_range_m());

  axis_ = nominal_axis(channel.axis());
  if (kind_ != hil::v1::CHANNEL_KIND_THERMAL) {
    if (axis_.isZero()) throw std::invalid_argument(where + "axis: must be x, y or z");
    // Tilt the axis by `tilt` towards a direction perpendicular to it, at angle tilt_direction about it.
    const Eigen::Vector3d u = axis_.unitOrthogonal();
    const Eigen::Vector3d w = axis_.cross(u);
    const Eigen::Vector3d towards = std::cos(tilt_direction) * u + std::sin(tilt_direction) * w;
    axis_ = std::cos(tilt) * axis_ + std::sin(tilt) * towards;
  }
  // Cross-axis sensitivity to the two device axes perpendicular to the nominal one.
  response_ = axis_;
  if (kind_ != hil::v1::CHANNEL_KIND_THERMAL && (k1 != 0.0 || k2 != 0.0)) {
    const Eigen::Vector3d nominal = nominal_axis(channel.axis());
    const Eigen::Vector3d p1 = nominal.unitOrthogonal(), p2 = nominal.cross(p1);
    response_ += k1 * p1 + k2 * p2;
  }
  position_m_.setZero();
  if (kind_ == hil::v1::CHANNEL_KIND_ACCELEROMETER) {
    if (channel.position_m_size() == 3) position_m_ = {channel.position_m(0), channel.position_m(1), channel.position_m(2)};
    position_m_ += position_error;
  }
  eq6_ = channel.thermal_drift_law() == hil::v1::THERMAL_DRIFT_LAW_EQ6;
  gain_ = 1.0 + gamma;
  if (!std::isfinite(channel.thermal_drift_unit_per_c())) throw std::invalid_argument(where + "thermal_drift: must be finite");
  drift_unit_per_c_ = (eq6_ ? 0.0 : channel.thermal_drift_unit_per_c()) + e0;

  errors_.set_name(channel.name());
  errors_.set_offset_unit(offset);
  errors_.set_sensitivity_error(gamma);
  errors_.set_misalignment_rad(std::abs(tilt));
  for (int i = 0; i < 3; ++i) errors_.add_sensitive_axis(axis_[i]);
  errors_.set_thermal_offset_unit_per_c(e0);
  errors_.set_rng_stream(stream);
  errors_.add_cross_axis(k1);
  errors_.add_cross_axis(k2);
  for (int i = 0; i < 3; ++i) errors_.add_position_m(position_m_[i]);
}

namespace {
// ∫ TD dT of the paper's eq. 6 (TD in deg/s/°C, T in °C): F(T) = 0.1 T² + (0.002/3) T³ + 0.000003 T⁴ deg/s.
double eq6_integral_deg_s(double t_c) { return t_c * t_c * (0.1 + t_c * (0.002 / 3.0 + t_c * 0.000003)); }
}  // namespace

double SensorModel::offset(double temperature_c) const {
  double drift = drift_unit_per_c_ * (temperature_c - kThermalReferenceC);
  if (eq6_) {
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    drift += (eq6_integral_deg_s(temperature_c) - eq6_integral_deg_s(kThermalReferenceC)) * kDegToRad;
  }
  return errors_.offset_unit() + drift;
}

}  // namespace hil::device
