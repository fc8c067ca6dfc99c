#include "common/base/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shoal {
namespace {

TEST(RngTest, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs |= (x != c.NextU64());
  }
  EXPECT_TRUE(differs);
}

TEST(RngTest, DerivedStreamsAreIndependentOfOrder) {
  Rng s1 = Rng::Derive(7, 3, 5);
  Rng other = Rng::Derive(7, 5, 3);
  Rng s2 = Rng::Derive(7, 3, 5);
  EXPECT_EQ(s1.NextU64(), s2.NextU64());
  EXPECT_NE(Rng::Derive(7, 3, 5).NextU64(), other.NextU64());
}

TEST(RngTest, UniformAndNormalMoments) {
  Rng r(1);
  double sum = 0, sum2 = 0, nsum = 0, nsum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.Uniform(-1.0, 1.0);
    ASSERT_GE(u, -1.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    const double z = r.Normal();
    nsum += z;
    nsum2 += z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0 / 3.0, 0.01);
  EXPECT_NEAR(nsum / n, 0.0, 0.01);
  EXPECT_NEAR(nsum2 / n, 1.0, 0.02);
}

TEST(RngTest, UniformIntCoversRange) {
  Rng r(9);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 30000; ++i) ++counts[r.UniformInt(3)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace shoal
