#include "hil/device/rng.hpp"

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

// Bit-identical results need every a*b + c rounded twice, never fused into an FMA, whatever the target
// and the project's flags (GCC and Clang contract by default in C++ where FMA exists). After the
// includes, so that it applies to this file's functions only.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

namespace hil::device {
namespace {

// Keeps stream 0 of a seed away from the plain splitmix64 sequence of that seed.
constexpr std::uint64_t kStreamSalt = 0x5354'5245'414D'0001ULL;  // "STREAM" 1

constexpr double kLn2Hi = 0x1.62e42feep-1;  // 33 significant bits: k * kLn2Hi is exact for |k| < 2^20
constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
constexpr double kInvLn2 = 0x1.71547652b82fep+0;
constexpr double kSqrtHalf = 0x1.6a09e667f3bcdp-1;

// ---------------------------------------------------------------------------------------------
// Ziggurat for the standard normal, N = 256 layers of equal area v under f(x) = exp(-x²/2), x >= 0.
// r and v solve the closure condition (x[256] = 0) to 50 digits, rounded to double:
//   v = r f(r) + ∫_r^∞ f(x) dx,  x[1] = r,  x[i] = f⁻¹(f(x[i-1]) + v / x[i-1])  (i = 2..255),
//   x[0] = v / f(r) (the base strip, rectangle plus tail, stretched to a rectangle),  x[256] = 0.
// Layer i (1..255) is [0, x[i]] x [f(x[i]), f(x[i+1])]; its part left of x[i+1] lies under the curve.
constexpr int kLayers = 256;
constexpr double kZigguratR = 0x1.d3bb48209ad33p+1;  // 3.654152885361009
constexpr double kZigguratV = 0x1.43016a5a43732p-8;  // 0.004928673233974655

using detail::ZigguratTables;

ZigguratTables build_ziggurat_tables() {
  ZigguratTables t{};
  const auto f = [](double x) { return portable_exp(-0.5 * x * x); };
  t.x[0] = kZigguratV / f(kZigguratR);
  t.x[1] = kZigguratR;
  for (int i = 2; i < kLayers; ++i) {
    t.x[i] = std::sqrt(-2.0 * portable_log(kZigguratV / t.x[i - 1] + f(t.x[i - 1])));
  }
  t.x[kLayers] = 0.0;
  for (int i = 0; i <= kLayers; ++i) t.f[i] = f(t.x[i]);
  t.f[kLayers] = 1.0;
  for (int i = 0; i < kLayers; ++i) t.ratio[i] = t.x[i + 1] / t.x[i];
  return t;
}

}  // namespace

// Function-local so that a generator made during another translation unit's static initialisation still
// finds the table built.
const ZigguratTables& detail::ziggurat_tables() {
  static const ZigguratTables tables = build_ziggurat_tables();
  return tables;
}

Rng Rng::for_stream(std::uint64_t seed, std::uint64_t stream) {
  SplitMix64 seeder(SplitMix64::mix(seed) ^ SplitMix64::mix(stream ^ kStreamSalt));
  State s{};
  for (auto& word : s) word = seeder.next();
  // Four outputs of a bijection on four distinct inputs are never all zero.
  return Rng(s);
}

Rng Rng::from_state(const State& state) {
  if ((state[0] | state[1] | state[2] | state[3]) == 0) {
    throw std::invalid_argument("Rng::from_state: state must not be all zero");
  }
  return Rng(state);
}

// One draw, exactly:
//   bits = next(); layer = bits & 0xFF; negative = bit 8; a = ((bits >> 12) + 0.5) 2^-52 in (0, 1).
//   If a < ratio[layer]: return ±a x[layer].
//   Layer 0: return ±(a draw from the tail beyond r, normal_tail()).
//   Else x = a x[layer], y = f[layer] + uniform() (f[layer+1] - f[layer]); if y < exp(-x²/2) return ±x.
//   Otherwise start again with a new next().
double Rng::normal_outside_rectangle(std::uint64_t bits, double a) {
  const ZigguratTables& z = *ziggurat_;
  for (;;) {
    const unsigned layer = static_cast<unsigned>(bits & 0xFFU);
    if (a < z.ratio[layer]) return with_sign_bit_8(a * z.x[layer], bits);
    if (layer == 0) return with_sign_bit_8(normal_tail(), bits);
    const double x = a * z.x[layer];
    const double y = z.f[layer] + uniform() * (z.f[layer + 1] - z.f[layer]);
    if (y < portable_exp(-0.5 * x * x)) return with_sign_bit_8(x, bits);
    bits = next();
    a = (static_cast<double>(bits >> 12) + 0.5) * 0x1.0p-52;
  }
}

// Marsaglia (1964): x = -ln(U1)/r, y = -ln(U2), accept when 2y > x²; returns r + x. U in (0, 1].
double Rng::normal_tail() {
  for (;;) {
    const double x = -portable_log(1.0 - uniform()) / kZigguratR;
    const double y = -portable_log(1.0 - uniform());
    if (y + y > x * x) return kZigguratR + x;
  }
}

// e^x = 2^k e^r with k = round(x / ln 2), r = x - k ln 2 in [-ln2/2, ln2/2], e^r by its Taylor
// polynomial of degree 13 (truncation < 5e-18 relative).
double portable_exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.782712893384) return std::numeric_limits<double>::infinity();
  if (x < -745.1332191019412) return 0.0;
  const double k = std::floor(x * kInvLn2 + 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // Two scalings keep 2^k representable when e^x is subnormal or near overflow.
  const int ki = static_cast<int>(k);
  const int k1 = ki / 2;
  return std::ldexp(std::ldexp(p, k1), ki - k1);
}

// ln x = e ln 2 + ln m with x = m 2^e, m in [√½, √2); ln m = 2 atanh(t), t = (m-1)/(m+1), |t| < 0.172,
// by the series 2t Σ t^{2j}/(2j+1) up to j = 11 (truncation < 1e-18 relative).
double portable_log(double x) {
  if (std::isnan(x) || x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (std::isinf(x)) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // exact, also for subnormal x; m in [0.5, 1)
  if (m < kSqrtHalf) {
    m += m;
    --e;
  }
  const double t = (m - 1.0) / (m + 1.0);
  const double s = t * t;
  double p = 1.0 / 23.0;
  p = p * s + 1.0 / 21.0;
  p = p * s + 1.0 / 19.0;
  p = p * s + 1.0 / 17.0;
  p = p * s + 1.0 / 15.0;
  p = p * s + 1.0 / 13.0;
  p = p * s + 1.0 / 11.0;
  p = p * s + 1.0 / 9.0;
  p = p * s + 1.0 / 7.0;
  p = p * s + 1.0 / 5.0;
  p = p * s + 1.0 / 3.0;
  p = p * s + 1.0;
  const double ed = static_cast<double>(e);
  return ed * kLn2Hi + (ed * kLn2Lo + 2.0 * t * p);
}

}  // namespace hil::device
