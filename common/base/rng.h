// Seeded pseudo-random generator used by every random source in shoal.
//
// xoshiro256** seeded through SplitMix64, with distributions written out here
// rather than taken from <random>: the standard distributions are
// implementation-defined, and results must be identical for a seed on every
// build. Derived streams (Rng::Derive) let parallel work draw from independent
// sequences keyed by (seed, a, b), so results do not depend on thread count.
// Not thread-safe: one Rng per thread of work.
#pragma once

#include <cmath>
#include <cstdint>

namespace shoal {

class Rng {
 public:
  explicit Rng(uint64_t seed) { Seed(seed); }

  // An independent stream for work item (a, b) of a run seeded with `seed`.
  static Rng Derive(uint64_t seed, uint64_t a, uint64_t b = 0) {
    uint64_t x = seed ^ 0x6a09e667f3bcc909ULL;
    x = Mix(x + 0x9e3779b97f4a7c15ULL * (a + 1));
    x = Mix(x + 0xbf58476d1ce4e5b9ULL * (b + 1));
    return Rng(x);
  }

  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform01() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  // Uniform integer in [0, n); n > 0. Lemire's multiply-shift, unbiased enough
  // for n far below 2^32 (all uses here).
  uint32_t UniformInt(uint32_t n) {
    return static_cast<uint32_t>(((NextU64() >> 32) * static_cast<uint64_t>(n)) >> 32);
  }
  bool Bernoulli(double p) { return Uniform01() < p; }
  // Standard normal by Box-Muller (no cached second value: keeps the stream
  // position a pure function of the number of calls).
  double Normal() {
    double u1 = Uniform01();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = Uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t Mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  void Seed(uint64_t seed) {
    uint64_t x = seed;
    for (auto& s : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      s = Mix(x);
    }
  }
  uint64_t s_[4];
};

}  // namespace shoal
