#include "common/farm/ownership.h"

#include <gtest/gtest.h>

#include <map>

namespace shoal::farm {
namespace {

TEST(Ownership, EveryWorkerComputesTheSameOwner) {
  for (uint64_t q = 1; q < 200; ++q) {
    const uint32_t a = OwnerOf(q, {1, 2, 3});
    EXPECT_EQ(a, OwnerOf(q, {3, 1, 2}));
    EXPECT_EQ(a, Succession(q, {2, 3, 1}).front());
  }
}

TEST(Ownership, ADeadWorkersRequestsMoveAndNoOthers) {
  std::map<uint32_t, int> owned;
  for (uint64_t q = 1; q <= 3000; ++q) {
    const uint32_t before = OwnerOf(q * 0x10001, {1, 2, 3});
    ++owned[before];
    const uint32_t after = OwnerOf(q * 0x10001, {1, 3});
    const uint32_t expected = before != 2 ? before : Succession(q * 0x10001, {1, 2, 3})[1];
    EXPECT_EQ(after, expected) << q;
  }
  for (uint32_t w : {1u, 2u, 3u}) {
    EXPECT_GT(owned[w], 850) << w;  // about a third each
    EXPECT_LT(owned[w], 1150) << w;
  }
}

TEST(Membership, AWorkerIsLiveUntilItsDeadlineOrUntilItSaysItStops) {
  Membership m(1, 1000);
  EXPECT_EQ(m.Live(0), std::vector<uint32_t>{1});
  m.Heard(2, 100, false);
  m.Heard(3, 100, false);
  EXPECT_EQ(m.Live(1100), (std::vector<uint32_t>{1, 2, 3}));
  EXPECT_EQ(m.Live(1101), std::vector<uint32_t>{1});
  m.Heard(2, 1200, false);
  m.Heard(3, 1200, true);
  EXPECT_EQ(m.Live(1300), (std::vector<uint32_t>{1, 2}));
  m.Heard(1, 5000, true);  // its own heartbeat changes nothing
  EXPECT_EQ(m.Live(5000), std::vector<uint32_t>{1});
}

}  // namespace
}  // namespace shoal::farm
