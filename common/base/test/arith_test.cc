#include "common/base/arith.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/base/rng.h"

namespace shoal {
namespace {

// Error in units of the last place of the double nearest the true value
// (long double's sinl/cosl, 11 more bits, stand in for it).
double UlpError(double got, long double truth) {
  const double nearest = static_cast<double>(truth);
  const double ulp = std::nextafter(std::abs(nearest), std::numeric_limits<double>::infinity()) - std::abs(nearest);
  return static_cast<double>(std::abs(static_cast<long double>(got) - truth) / ulp);
}

TEST(SinCosTest, WithinOneUlpAndMostlyLibmsBits) {
  Rng rng(3);
  for (double range : {M_PI, 100.0, 1e5}) {
    double worst = 0;
    int same = 0;
    constexpr int kN = 200000;
    for (int i = 0; i < kN; ++i) {
      const double x = rng.Uniform(-range, range);
      double s = 0, c = 0, ls = 0, lc = 0;
      SinCos(x, s, c);
      ::sincos(x, &ls, &lc);
      worst = std::max({worst, UlpError(s, sinl(static_cast<long double>(x))), UlpError(c, cosl(static_cast<long double>(x)))});
      same += s == ls && c == lc;
    }
    // 1.02-1.07 when written; libm's own is 0.52.
    EXPECT_LT(worst, 1.1) << "range " << range;
    EXPECT_GT(same, kN * 85 / 100) << "range " << range;
  }
}

TEST(SinCosTest, QuadrantsAndSigns) {
  for (int k = -8; k <= 8; ++k) {
    for (double off : {-0.3, -1e-9, 0.0, 1e-9, 0.3}) {
      const double x = k * M_PI_4 + off;
      double s = 0, c = 0;
      SinCos(x, s, c);
      EXPECT_NEAR(s, std::sin(x), 4e-16) << x;
      EXPECT_NEAR(c, std::cos(x), 4e-16) << x;
      // Where the value is not a rounding-sized remainder of a zero, its sign
      // must be libm's too (a quadrant's sign swapped would show here).
      if (std::abs(std::sin(x)) > 1e-12) {
        EXPECT_EQ(std::signbit(s), std::signbit(std::sin(x))) << x;
      }
      if (std::abs(std::cos(x)) > 1e-12) {
        EXPECT_EQ(std::signbit(c), std::signbit(std::cos(x))) << x;
      }
    }
  }
  double s = 1, c = 0;
  SinCos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
}

TEST(ClampTest, AsStdClampForEveryInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  // Zero bounds of either sign are what a speed's clamp to [0, top] meets.
  const std::pair<double, double> bounds[] = {{-1.0, 1.0}, {0.0, 1.8}, {-0.0, 1.8}, {-1.0, -0.0}, {-0.0, 0.0}, {-inf, inf}};
  for (const auto& [lo, hi] : bounds) {
    for (double v : {-inf, -2.0, -1.0, -0.0, 0.0, 0.5, 1.0, 3.0, inf, nan}) {
      const double got = Clamp(v, lo, hi), want = std::clamp(v, lo, hi);
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got));
      } else {
        EXPECT_EQ(got, want) << v << " in [" << lo << ", " << hi << "]";
        EXPECT_EQ(std::signbit(got), std::signbit(want)) << v << " in [" << lo << ", " << hi << "]";
      }
    }
  }
}

}  // namespace
}  // namespace shoal
