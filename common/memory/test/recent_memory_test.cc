#include "common/memory/recent_memory.h"

#include <gtest/gtest.h>

namespace shoal::memory {
namespace {

TEST(RecentMemory, KeepsTheLastPairsOldestFirst) {
  RecentMemory m(3);
  for (uint64_t t = 0; t < 5; ++t) m.Record({.tick = t});
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.recorded(), 5u);
  EXPECT_EQ(m[0].tick, 2u);
  EXPECT_EQ(m[2].tick, 4u);
  auto snap = m.Snapshot();
  EXPECT_EQ(snap.front().tick, 2u);
  m.Clear();
  EXPECT_EQ(m.size(), 0u);
}

TEST(RecentMemory, ZeroCapacityIsRefused) { EXPECT_THROW(RecentMemory(0), std::invalid_argument); }

TEST(RecentMemory, DiscreteActionFollowsTheTurnSign) {
  EXPECT_EQ(DiscreteAction(0.01, 0.001), -1);
  EXPECT_EQ(DiscreteAction(-0.01, 0.001), 1);
  EXPECT_EQ(DiscreteAction(0.0005, 0.001), 0);
}

}  // namespace
}  // namespace shoal::memory
