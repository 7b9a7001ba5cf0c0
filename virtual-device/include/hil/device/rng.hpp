// Deterministic random numbers for the virtual device.
//
// Same (seed, stream) -> the same bits on every platform and compiler: the generators are integer
// arithmetic, and normal() uses only IEEE-754 basic operations (+ - * / sqrt, exact frexp/ldexp), never
// the standard library's distributions or libm's transcendental functions, whose results differ between
// implementations. rng.cpp keeps a*b + c from being fused into FMAs for itself; the guarantee holds unless
// the build forces Clang's -ffp-contract=fast (which overrides that) or enables -ffast-math
// (docs/analog-chain.md: determinism).
#pragma once

#include <array>
#include <bit>
#include <cstdint>

namespace hil::device {

namespace detail {
// The ziggurat of Rng::normal(), N = 256 layers (rng.cpp builds it once).
struct ZigguratTables {
  double x[257];      // layer abscissae: x[0] = v / f(r), x[1] = r, ..., x[256] = 0
  double f[257];      // exp(-x[i]² / 2)
  double ratio[256];  // x[i+1] / x[i]
};
const ZigguratTables& ziggurat_tables();
}  // namespace detail

// splitmix64 (Steele, Lea, Flood 2014; Vigna's reference C code). Used only to expand seeds.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t state) : state_(state) {}

  constexpr std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix(state_);
  }

  // The splitmix64 finaliser: a bijection on 64-bit words with full avalanche.
  static constexpr std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

// xoshiro256** 1.0 (Blackman, Vigna 2018) with a uniform double and a ziggurat normal.
class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;

  // Independent generator for one consumer: the splitmix64 seeder starts at
  // mix(seed) XOR mix(stream XOR kStreamSalt), and its first four outputs are the xoshiro state.
  static Rng for_stream(std::uint64_t seed, std::uint64_t stream);

  // A generator in a given state (reference vectors, replay). Throws std::invalid_argument if all zero.
  static Rng from_state(const State& state);

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform on [0, 1): the top 53 bits of next() times 2^-53.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Standard normal, ziggurat with 256 layers (Marsaglia and Tsang 2000, in Doornik's 2005 form with the
  // layer index and the abscissa taken from separate bits; exact specification in rng.cpp). One next()
  // per draw in 98.5 % of draws, inline; the rest continue out of line and consume further outputs.
  double normal() {
    const std::uint64_t bits = next();
    const unsigned layer = static_cast<unsigned>(bits & 0xFFU);
    const double a = (static_cast<double>(bits >> 12) + 0.5) * 0x1.0p-52;
    if (a < ziggurat_->ratio[layer]) [[likely]] {
      return with_sign_bit_8(a * ziggurat_->x[layer], bits);
    }
    return normal_outside_rectangle(bits, a);
  }

  const State& state() const { return s_; }

 private:
  explicit Rng(const State& state) : s_(state), ziggurat_(&detail::ziggurat_tables()) {}

  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  // Bit 8 of the draw as the sign: a random sign must not become a mispredicted branch.
  static double with_sign_bit_8(double magnitude, std::uint64_t bits) {
    return std::bit_cast<double>(std::bit_cast<std::uint64_t>(magnitude) ^ ((bits & 0x100U) << 55));
  }

  double normal_outside_rectangle(std::uint64_t bits, double a);
  double normal_tail();

  State s_;
  const detail::ZigguratTables* ziggurat_;
};

// e^x and ln x from IEEE basic operations only, so that their results do not depend on the C library.
// Accurate to a few ulp; used by the ziggurat's rare paths and its table.
double portable_exp(double x);
double portable_log(double x);

}  // namespace hil::device
