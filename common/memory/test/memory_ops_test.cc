#include "common/memory/memory_ops.h"

#include <gtest/gtest.h>

namespace shoal::memory {
namespace {

TEST(RelativeNormalise, DividesByTheLouderEar) {
  const Relative r = RelativeNormalise(2.0, 8.0);
  EXPECT_DOUBLE_EQ(r.left, 0.25);
  EXPECT_DOUBLE_EQ(r.right, 1.0);
  const Relative z = RelativeNormalise(0, 0);
  EXPECT_EQ(z.left, 0);
  EXPECT_EQ(z.right, 0);
}

TEST(Mirror, AMemoryOfLeftAndStraightTurnsGainsMatchingRightTurns) {
  std::vector<SensorActionPair> pairs;
  for (int i = 0; i < 6; ++i) {
    SensorActionPair p;
    p.left = 1.0 + i;
    p.right = 0.5 + i;
    p.intensity = 0.5 * (p.left + p.right);
    p.action = static_cast<int8_t>(i % 2 == 0 ? -1 : 0);
    p.turn = p.action == -1 ? 0.05 : 0;
    p.tick = static_cast<uint64_t>(i);
    p.has_pose = true;
    pairs.push_back(p);
  }
  const auto before = Summarise(pairs);
  EXPECT_EQ(before.actions[2], 0u);
  const auto all = WithMirrors(pairs);
  ASSERT_EQ(all.size(), 12u);
  const auto after = Summarise(all);
  EXPECT_EQ(after.actions[0], 3u);
  EXPECT_EQ(after.actions[1], 6u);
  EXPECT_EQ(after.actions[2], 3u);  // every left turn has its right twin
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto& m = all[pairs.size() + i];
    EXPECT_EQ(m.left, pairs[i].right);
    EXPECT_EQ(m.right, pairs[i].left);
    EXPECT_EQ(m.action, -pairs[i].action);
    EXPECT_EQ(m.turn, -pairs[i].turn);
    EXPECT_EQ(m.intensity, pairs[i].intensity);
    EXPECT_EQ(m.tick, pairs[i].tick + 7);  // a second episode after the first, one tick apart
    EXPECT_FALSE(m.has_pose);
    EXPECT_EQ(Mirror(m).left, pairs[i].left);  // mirroring twice is the identity on what was heard
  }
}

TEST(Summarise, CountsActionsTrendsAndUsableDifferences) {
  std::vector<SensorActionPair> p(4);
  p[0] = {.left = 1, .intensity = 1, .right = 1, .action = 0, .time = 0};
  p[1] = {.left = 2, .intensity = 1.5, .right = 1, .action = -1, .time = 0.02};
  p[2] = {.left = 1, .intensity = 1.02, .right = 1.04, .action = 1, .time = 0.04};
  p[3] = {.left = 1, .intensity = 1.02, .right = 1, .action = 1, .time = 0.06};
  const MemoryStats s = Summarise(p);
  EXPECT_EQ(s.pairs, 4u);
  EXPECT_EQ(s.actions[0], 1u);
  EXPECT_EQ(s.actions[1], 1u);
  EXPECT_EQ(s.actions[2], 2u);
  EXPECT_EQ(s.rising, 1u);
  EXPECT_EQ(s.dropping, 1u);
  EXPECT_EQ(s.stable, 1u);
  EXPECT_DOUBLE_EQ(s.usable_fraction, 0.25);  // only pair 1 differs by >= 5 %
  EXPECT_DOUBLE_EQ(s.intensity_max, 1.5);
  EXPECT_NEAR(s.seconds, 0.06, 1e-12);
}

}  // namespace
}  // namespace shoal::memory
