// A robot's chirp (§4.1.4): a linear sweep across its band, 400 ms every
// second by default, its amplitude ramped in and out with a raised cosine —
// the dissertation's robots "bumped" because a speaker cone cannot start moving at
// once — and made in floating point, never through a truncating integer
// conversion.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace shoal::acoustics {

struct ChirpParams {
  double sample_rate = 11025;  // Hz
  double f_start = 300, f_end = 500;  // Hz
  double duration = 0.4;       // s of sweep in every period
  double period = 1.0;         // s
  double ramp = 0.02;          // s of raised-cosine fade at each end
  double amplitude = 0.5;      // of full scale (1.0)
  void Validate() const;       // throws std::invalid_argument naming the field
};

// One period: the sweep, then silence.
std::vector<float> ChirpPeriod(const ChirpParams& p);

// Endless chirping from a sample clock: Render(n0, out) writes samples
// n0 .. n0 + out.size() - 1 (sample 0 starts a sweep). Nothing allocated.
class ChirpSource {
 public:
  explicit ChirpSource(const ChirpParams& p);
  void Render(int64_t first_sample, std::span<float> out, float gain = 1.0f) const;
  // Adds instead of writing, for mixing several sources into one channel.
  void Mix(int64_t first_sample, std::span<float> out, float gain) const;
  const ChirpParams& params() const { return p_; }
  int64_t period_samples() const { return static_cast<int64_t>(period_.size()); }

 private:
  ChirpParams p_;
  std::vector<float> period_;
};

// 16-bit PCM for a sound card: rounded and clipped, never wrapped.
int16_t ToPcm16(float x);

}  // namespace shoal::acoustics
