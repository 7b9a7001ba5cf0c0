#include "servo_exact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hil::rig::detail {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// tanh(x) rounds to ±1 in double beyond |x| ≈ 19.06; 20 leaves a margin.
constexpr double kBandInSmoothingWidths = 20.0;
// Runge-Kutta steps in the band: h·L <= 0.005 with L the largest |∂ω'/∂ω| there, and a step moves ω
// by at most 1/20 of ω_s (the scale over which tanh(ω/ω_s) bends), whichever is shorter.
constexpr double kBandStepTimesRate = 0.005;
constexpr double kBandStepInSmoothingWidths = 0.05;
// ω is monotone over a held input (a scalar autonomous ODE), so an interval crosses each of its at
// most eight breakpoints once; more pieces than this would be a defect.
constexpr long kMaxClosedFormPieces = 64;
constexpr int kMaxBisections = 200;

// ω' = a·ω + c on one piece.
struct AffinePiece {
  double a = 0, c = 0;
};

// The branch of the amplifier's clamp active at the probe rate, as i = i0 + i1·ω, and the friction at
// its saturated sign: the piece's affine right-hand side.
AffinePiece affine_piece_at(const ServoDynamics& d, double commanded_a, double probe_rad_s) {
  const double r = d.resistance_ohm, ke = d.ke_v_s_per_rad, vs = d.supply_v, lim = d.current_limit_a;
  double i0 = commanded_a, i1 = 0.0;
  const double lo_supply = (-vs - ke * probe_rad_s) / r;
  const double lo = std::max(-lim, lo_supply);
  if (commanded_a < lo) {
    i0 = -lim >= lo_supply ? -lim : -vs / r;
    i1 = -lim >= lo_supply ? 0.0 : -ke / r;
  }
  const double after_lo = std::max(commanded_a, lo);
  const double hi_supply = (vs - ke * probe_rad_s) / r;
  if (after_lo > std::min(lim, hi_supply)) {
    i0 = lim <= hi_supply ? lim : vs / r;
    i1 = lim <= hi_supply ? 0.0 : -ke / r;
  }
  const double friction_sign = probe_rad_s > 0.0 ? 1.0 : -1.0;
  return {(d.kt_nm_per_a * i1 - d.viscous_nm_s_per_rad) / d.inertia_kg_m2,
          (d.kt_nm_per_a * i0 - d.coulomb_nm * friction_sign) / d.inertia_kg_m2};
}

// Every rate where the right-hand side may change form for this commanded current, sorted: the
// clamp's kinks (where a limit meets the command or another limit) and the friction band's edges.
struct Breakpoints {
  std::array<double, 8> rad_s{};
  int count = 0;
  void add(double w) {
    if (std::isfinite(w)) rad_s[static_cast<std::size_t>(count++)] = w;
  }
};
Breakpoints breakpoints_for(const ServoDynamics& d, double commanded_a) {
  Breakpoints b;
  const double r = d.resistance_ohm, ke = d.ke_v_s_per_rad, vs = d.supply_v, lim = d.current_limit_a;
  if (ke > 0.0) {
    // (±Vs − Ke·ω)/R meets ±I_lim or the command.
    b.add((vs - r * lim) / ke);
    b.add((-vs + r * lim) / ke);
    b.add((vs + r * lim) / ke);
    b.add((-vs - r * lim) / ke);
    b.add((vs - r * commanded_a) / ke);
    b.add((-vs - r * commanded_a) / ke);
  }
  const double band = friction_band_rad_s(d);
  if (band > 0.0) {
    b.add(band);
    b.add(-band);
  }
  std::sort(b.rad_s.begin(), b.rad_s.begin() + b.count);
  return b;
}

// The nearest breakpoint strictly beyond ω in the direction of motion (±∞ if none).
double next_breakpoint(const Breakpoints& b, double omega, int direction) {
  if (direction > 0) {
    for (int k = 0; k < b.count; ++k) {
      if (b.rad_s[static_cast<std::size_t>(k)] > omega) return b.rad_s[static_cast<std::size_t>(k)];
    }
    return kInfinity;
  }
  for (int k = b.count - 1; k >= 0; --k) {
    if (b.rad_s[static_cast<std::size_t>(k)] < omega) return b.rad_s[static_cast<std::size_t>(k)];
  }
  return -kInfinity;
}

// exp([[0, 1], [0, a]]·s) applied to (θ, ω) with the affine input c, written so that no term cancels:
// ω(s) = ω + g·s·φ1(a·s), θ(s) = θ + ω·s + g·s²·φ2(a·s), g = a·ω + c.
void advance_affine(const AffinePiece& f, double g, double s, PlantState& y) {
  const double z = f.a * s;
  y.theta_rad += y.omega_rad_s * s + g * s * s * phi2(z);
  y.omega_rad_s += g * s * phi1(z);
}

PlantState rk4_step(const ServoDynamics& d, double commanded_a, const PlantState& y, double s) {
  const double w = y.omega_rad_s;
  const double k1 = d.acceleration(commanded_a, w);
  const double w2 = w + 0.5 * s * k1;
  const double k2 = d.acceleration(commanded_a, w2);
  const double w3 = w + 0.5 * s * k2;
  const double k3 = d.acceleration(commanded_a, w3);
  const double w4 = w + s * k3;
  const double k4 = d.acceleration(commanded_a, w4);
  return {y.theta_rad + s / 6.0 * (w + 2.0 * w2 + 2.0 * w3 + w4), w + s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)};
}

// Runge-Kutta steps inside the friction band until `left_s` is used or ω reaches `next` (then ω is set
// to it, the step length found by bisection). Returns whether it reached `next`.
bool propagate_in_band(const ServoDynamics& d, double commanded_a, double next, int direction, double& left_s,
                       PlantState& y, long& pieces) {
  const double rate = (d.viscous_nm_s_per_rad + d.kt_nm_per_a * d.ke_v_s_per_rad / d.resistance_ohm) /
                          d.inertia_kg_m2 +
                      d.coulomb_nm / (d.inertia_kg_m2 * d.coulomb_smoothing_rad_s);
  const double h_max = kBandStepTimesRate / rate;
  auto beyond = [&](const PlantState& z) { return direction * (z.omega_rad_s - next) >= 0.0; };
  while (left_s > 0.0) {
    const double g = std::abs(d.acceleration(commanded_a, y.omega_rad_s));
    const double h = g * h_max > kBandStepInSmoothingWidths * d.coulomb_smoothing_rad_s
                         ? kBandStepInSmoothingWidths * d.coulomb_smoothing_rad_s / g
                         : h_max;
    const double s = std::min(left_s, h);
    PlantState z = rk4_step(d, commanded_a, y, s);
    ++pieces;
    if (!beyond(z)) {
      y = z;
      left_s = s == left_s ? 0.0 : left_s - s;
      continue;
    }
    double lo = 0.0, hi = s;
    for (int k = 0; k < kMaxBisections; ++k) {
      const double mid = lo + 0.5 * (hi - lo);
      if (!(mid > lo && mid < hi)) break;
      (beyond(rk4_step(d, commanded_a, y, mid)) ? hi : lo) = mid;
    }
    y.theta_rad = rk4_step(d, commanded_a, y, hi).theta_rad;
    y.omega_rad_s = next;
    left_s = hi == left_s ? 0.0 : left_s - hi;
    return true;
  }
  return false;
}

}  // namespace

ServoDynamics ServoDynamics::of(const ServoOptions& o) {
  validate(o);
  ServoDynamics d;
  d.kt_nm_per_a = o.motor.kt_nm_per_a;
  d.inertia_kg_m2 = total_inertia_kg_m2(o);
  d.resistance_ohm = o.motor.resistance_ohm;
  d.ke_v_s_per_rad = o.motor.ke_v_s_per_rad;
  d.supply_v = o.amplifier.supply_v;
  d.current_limit_a = std::min(o.amplifier.current_limit_a, o.amplifier.gain_a_per_v * o.controller.command_limit_v);
  d.viscous_nm_s_per_rad = o.friction.viscous_nm_s_per_rad;
  d.coulomb_nm = o.friction.coulomb_nm;
  d.coulomb_smoothing_rad_s = o.friction.coulomb_smoothing_rad_s;
  return d;
}

double ServoDynamics::current_a(double commanded_a, double omega_rad_s) const {
  // What the supply can push through R against the back-EMF, and the amplifier's own limit.
  const double hi = std::min(current_limit_a, (supply_v - ke_v_s_per_rad * omega_rad_s) / resistance_ohm);
  const double lo = std::max(-current_limit_a, (-supply_v - ke_v_s_per_rad * omega_rad_s) / resistance_ohm);
  return std::min(std::max(commanded_a, lo), hi);
}

double ServoDynamics::acceleration(double commanded_a, double omega_rad_s) const {
  // tanh(x) is ±1 in double beyond |x| ≈ 19.06: not evaluated there (the same bits, a third of the cost).
  const double x = omega_rad_s / coulomb_smoothing_rad_s;
  const double friction = std::abs(x) >= kBandInSmoothingWidths ? std::copysign(1.0, x) : std::tanh(x);
  const double torque = kt_nm_per_a * current_a(commanded_a, omega_rad_s) - viscous_nm_s_per_rad * omega_rad_s -
                        coulomb_nm * friction;
  return torque / inertia_kg_m2;
}

double friction_band_rad_s(const ServoDynamics& d) {
  return d.coulomb_nm > 0.0 ? kBandInSmoothingWidths * d.coulomb_smoothing_rad_s : 0.0;
}

namespace {

// Taylor coefficients of φ1 (1/(k+1)!) and φ2 (1/(k+2)!), k = 0..19.
struct PhiSeries {
  std::array<double, 20> phi1{}, phi2{};
  constexpr PhiSeries() {
    double f = 1.0;  // k!
    for (int k = 0; k < 22; ++k) {
      if (k > 0) f *= k;
      if (k >= 1 && k - 1 < 20) phi1[static_cast<std::size_t>(k - 1)] = 1.0 / f;
      if (k >= 2 && k - 2 < 20) phi2[static_cast<std::size_t>(k - 2)] = 1.0 / f;
    }
  }
};
constexpr PhiSeries kPhiSeries;

// Horner over the first `terms` coefficients: below |z| = 1e-2, 7 terms leave out less than
// |z|⁷/8! < 3e-19 of a sum near 1; below |z| = 1, 20 terms less than 1/21! ≈ 2e-20.
double series(const std::array<double, 20>& c, double z) {
  const int terms = std::abs(z) < 1e-2 ? 7 : 20;
  double sum = c[static_cast<std::size_t>(terms - 1)];
  for (int k = terms - 2; k >= 0; --k) sum = sum * z + c[static_cast<std::size_t>(k)];
  return sum;
}

}  // namespace

double phi1(double z) { return std::abs(z) < 1.0 ? series(kPhiSeries.phi1, z) : std::expm1(z) / z; }

double phi2(double z) { return std::abs(z) < 1.0 ? series(kPhiSeries.phi2, z) : (std::expm1(z) - z) / (z * z); }

long propagate_exactly(const ServoDynamics& d, double commanded_a, double duration_s, PlantState& y) {
  if (!(duration_s >= 0.0) || !std::isfinite(duration_s)) {
    throw std::invalid_argument("servo.advance_to: the interval must be finite and >= 0");
  }
  const Breakpoints b = breakpoints_for(d, commanded_a);
  const double band = friction_band_rad_s(d);
  double left_s = duration_s;
  long pieces = 0;
  int arrived_from = 0;  // the direction in which ω reached the breakpoint it sits on, 0 if none
  for (long visited = 0; left_s > 0.0; ++visited) {
    if (visited > kMaxClosedFormPieces) throw std::logic_error("servo: exact propagation crossed too many breakpoints");
    const double g0 = d.acceleration(commanded_a, y.omega_rad_s);
    const int direction = g0 > 0.0 ? 1 : (g0 < 0.0 ? -1 : 0);
    // At rest, or at an equilibrium that sits on a breakpoint (the rate turns back there).
    if (direction == 0 || direction == -arrived_from) {
      y.theta_rad += y.omega_rad_s * left_s;
      ++pieces;
      break;
    }
    const double next = next_breakpoint(b, y.omega_rad_s, direction);
    const double probe = std::isfinite(next) ? y.omega_rad_s + 0.5 * (next - y.omega_rad_s)
                                             : y.omega_rad_s + direction * std::max(1.0, std::abs(y.omega_rad_s));
    if (std::abs(probe) < band) {
      arrived_from = propagate_in_band(d, commanded_a, next, direction, left_s, y, pieces) ? direction : 0;
      continue;
    }
    const AffinePiece f = affine_piece_at(d, commanded_a, probe);
    const double g = f.a * y.omega_rad_s + f.c;
    ++pieces;
    if (g * direction <= 0.0) {  // the piece's own rate at ω rounds to rest: ω stays
      y.theta_rad += y.omega_rad_s * left_s;
      break;
    }
    // Time to reach `next`: ω(t) − ω = g·(e^{a·t} − 1)/a, solved for t (never, if the piece's
    // equilibrium lies before it).
    double t_hit_s = kInfinity;
    if (std::isfinite(next)) {
      const double delta = next - y.omega_rad_s;
      if (f.a == 0.0) {
        t_hit_s = delta / g;
      } else if (const double x = f.a * delta / g; x > -1.0) {
        t_hit_s = std::log1p(x) / f.a;
      }
    }
    if (!(t_hit_s < left_s)) {
      advance_affine(f, g, left_s, y);
      break;
    }
    advance_affine(f, g, t_hit_s, y);
    y.omega_rad_s = next;
    left_s -= t_hit_s;
    arrived_from = direction;
  }
  return pieces;
}

}  // namespace hil::rig::detail
