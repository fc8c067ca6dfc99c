#include "common/acoustics/chirp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shoal::acoustics {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

void ChirpParams::Validate() const {
  // The upper bounds keep one period's samples (allocated whole) small: a
  // fuzzed scenario with a 5725 s period asked for gigabytes.
  Require(std::isfinite(sample_rate) && sample_rate >= 1000 && sample_rate <= 384000,
          "sample_rate = " + std::to_string(sample_rate) + ": expected 1000 to 384000 Hz");
  const double nyquist = sample_rate / 2;
  Require(f_start > 0 && f_end > f_start, "chirp band " + std::to_string(f_start) + "-" + std::to_string(f_end) +
                                              " Hz: expected 0 < start < end");
  Require(f_end < nyquist, "chirp band ends at " + std::to_string(f_end) + " Hz: above the Nyquist frequency " +
                               std::to_string(nyquist) + " Hz of sample_rate " + std::to_string(sample_rate));
  Require(duration > 0 && period >= duration && period <= 60,
          "chirp duration " + std::to_string(duration) + " s, period " + std::to_string(period) +
              " s: expected 0 < duration <= period <= 60 s");
  Require(ramp >= 0 && 2 * ramp <= duration, "chirp ramp " + std::to_string(ramp) + " s: expected 0 <= 2 ramp <= duration");
  Require(amplitude > 0 && amplitude <= 1, "chirp amplitude " + std::to_string(amplitude) + ": expected (0, 1]");
}

std::vector<float> ChirpPeriod(const ChirpParams& p) {
  p.Validate();
  const auto n = static_cast<size_t>(std::llround(p.period * p.sample_rate));
  const auto sweep = static_cast<size_t>(std::llround(p.duration * p.sample_rate));
  const double k = (p.f_end - p.f_start) / p.duration;  // Hz per second
  std::vector<float> out(n, 0.0f);
  for (size_t i = 0; i < sweep && i < n; ++i) {
    const double t = static_cast<double>(i) / p.sample_rate;
    double env = 1.0;
    if (p.ramp > 0) {
      const double edge = std::min(t, p.duration - t);
      if (edge < p.ramp) env = 0.5 - 0.5 * std::cos(M_PI * edge / p.ramp);
    }
    out[i] = static_cast<float>(p.amplitude * env * std::sin(2 * M_PI * (p.f_start * t + 0.5 * k * t * t)));
  }
  return out;
}

ChirpSource::ChirpSource(const ChirpParams& p) : p_(p), period_(ChirpPeriod(p)) {}

void ChirpSource::Render(int64_t first, std::span<float> out, float gain) const {
  std::fill(out.begin(), out.end(), 0.0f);
  Mix(first, out, gain);
}

void ChirpSource::Mix(int64_t first, std::span<float> out, float gain) const {
  const auto n = static_cast<int64_t>(period_.size());
  int64_t at = ((first % n) + n) % n;  // a source delayed past the clock's start is mid-period
  for (float& x : out) {
    x += gain * period_[static_cast<size_t>(at)];
    if (++at == n) at = 0;
  }
}

int16_t ToPcm16(float x) {
  if (!(x == x)) return 0;  // NaN: silence rather than a full-scale click
  const float v = std::clamp(x, -1.0f, 1.0f) * 32767.0f;
  return static_cast<int16_t>(std::lround(v));
}

}  // namespace shoal::acoustics
