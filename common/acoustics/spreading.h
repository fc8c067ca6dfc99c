// Transmission loss of sound spreading from a source (§4.1):
// spherical in open air or deep water, 20 log10(R / R0) dB; cylindrical
// between two reflecting boundaries (shallow water), 10 log10(R / R0) dB.
// Closer than R0 there is no gain: a microphone on the speaker hears R0.
#pragma once

#include <algorithm>
#include <cmath>

namespace shoal::acoustics {

enum class Spreading { kSpherical, kCylindrical };

inline double TransmissionLossDb(Spreading s, double range, double r0 = 1.0) {
  const double r = std::max(range, r0);
  return (s == Spreading::kSpherical ? 20.0 : 10.0) * std::log10(r / r0);
}

// The factor on a pressure amplitude heard at `range`.
inline double AmplitudeGain(Spreading s, double range, double r0 = 1.0) {
  return std::pow(10.0, -TransmissionLossDb(s, range, r0) / 20.0);
}

}  // namespace shoal::acoustics
