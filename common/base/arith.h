// Arithmetic for the loops that step robots, inline.
#pragma once

#include <algorithm>
#include <cstdint>

namespace shoal {

// std::clamp's result, as a value. In the network's unrolled forward pass GCC
// 12 compiled std::clamp's reference result to a compare, a branch and a
// reload through memory; this form compiles to minsd/maxsd there. The same
// result as std::clamp for every input, NaN and signed zeros too (lo <= hi).
inline double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Sine and cosine together, for loops that step many headings side by side.
// libm's sincos is an opaque call with a table lookup and a branch on the
// argument's range, so a core stepping several robots waits on it. This one
// reduces x by pi/2 (Cody-Waite) and sums two polynomials; the 33-bit split of
// pi/2 and the compensated 1 - z/2 are devices of the classic fdlibm kernels,
// the polynomials our own fits. It is within 1.1 units in the last place of
// the true value (libm's within about 0.5), and the same as libm's in 9 of 10
// arguments (tested on |x| < 1e5). Its arithmetic is fixed, so it gives the
// same bits on every x86-64 CPU, which libm does not promise (it picks an FMA
// or a non-FMA path by CPU). Only the quadrant is chosen by branches, which a
// heading rarely changes from one step to the next.
//
// For finite x with |x| < 1e5 (beyond 1.6e6 the reduction is no longer
// exact; NaN and infinities are not handled). SinCos(-0.0) gives +0.0 for the
// sine, where libm gives -0.0; a robot's heading is never -0.0.
inline void SinCos(double x, double& sin_x, double& cos_x) {
  constexpr double kTwoOverPi = 0.6366197723675814;
  // pi/2 in three parts; the first two have 33 significant bits, so k times
  // either is exact for |k| < 2^20.
  constexpr double kPio2Hi = 1.5707963267341256, kPio2Mid = 6.077100506303966e-11, kPio2Lo = 2.0222662487959506e-21;
  // Adding and removing 1.5 * 2^52 rounds to the nearest integer without a
  // libm call (the build keeps strict IEEE arithmetic, so it is not folded).
  constexpr double kRound = 6755399441055744.0;
  const double k = (x * kTwoOverPi + kRound) - kRound;
  // The reduced argument as r + lo: what the two roundings below lose is kept
  // in lo (x - k * kPio2Hi itself is exact), which would otherwise be most of
  // the result's error.
  const double u = x - k * kPio2Hi, v = k * kPio2Mid;
  const double t = u - v;
  const double r = t - k * kPio2Lo;
  const double lo = ((u - t) - v) + ((t - r) - k * kPio2Lo);
  const double z = r * r;
  // (sin r / r - 1) / z and (cos r - 1 + z / 2) / z^2 as polynomials in z of
  // degree 5, Chebyshev fits on [0, (pi/4)^2] (errors 3.2e-17 and 2.3e-18 with
  // the coefficients rounded to double, well under a unit in the last place
  // of the result), summed in Estrin's scheme: half the depth of Horner's
  // rule, since a robot's next step waits on it.
  const double z2 = z * z, z4 = z2 * z2;
  const double ps = (-0.16666666666666666 + 0.008333333333330948 * z) +
                    (-0.00019841269836758574 + 2.755731610255244e-06 * z) * z2 +
                    (-2.5051131845003624e-08 + 1.5918129294866608e-10 * z) * z4;
  const double pc = (0.041666666666666664 + -0.0013888888888887398 * z) +
                    (2.480158729876569e-05 + -2.7557317271729793e-07 * z) * z2 +
                    (2.08761462684032e-09 + -1.1382632425521717e-11 * z) * z4;
  const double s = r + (lo + (r * z) * ps);
  // 1 - z/2 rounded, and what that rounding lost, added back with the tail.
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double c = w + (((1.0 - w) - hz) + (z2 * pc - r * lo));
  // Quadrant k mod 4: sin x = s, c, -s, -c and cos x = c, -s, -c, s.
  const auto q = static_cast<uint64_t>(static_cast<int64_t>(k));
  const bool odd = (q & 1) != 0;
  const double a = odd ? c : s, b = odd ? s : c;
  sin_x = (q & 2) != 0 ? -a : a;
  cos_x = ((q + 1) & 2) != 0 ? -b : b;
}

}  // namespace shoal
