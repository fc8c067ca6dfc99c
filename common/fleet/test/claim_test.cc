#include "common/fleet/claim.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace shoal::fleet {
namespace {

TEST(ClaimRange, ParsesAndRefuses) {
  const ClaimRange r = ParseClaimRange("3-12");
  EXPECT_EQ(r.first, 3u);
  EXPECT_EQ(r.last, 12u);
  EXPECT_EQ(r.size(), 10u);
  EXPECT_EQ(ParseClaimRange("7").size(), 1u);
  for (const char* bad : {"", "0-4", "5-2", "a-3", "1-", "-3", "1-200000", "1-2-3"}) {
    EXPECT_THROW(ParseClaimRange(bad), std::invalid_argument) << bad;
  }
  try {
    ParseClaimRange("5-2");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'5-2'"), std::string::npos) << e.what();
  }
}

// Claimants that heard each other split the free ids in one round, each
// computing its own share from the same view.
TEST(ChooseId, ClaimantsHeardTogetherTakeDistinctIds) {
  const ClaimRange range{1, 10};
  const std::vector<std::string> who = {"c:7:1", "a:7:1", "e:7:1", "b:7:1"};
  ClaimView common;
  common.running[2] = "old:1:1";  // a robot already running
  common.claims["z:1:1"] = 5;     // a claimant that decided already
  std::set<uint32_t> got;
  for (const std::string& me : who) {
    ClaimView v = common;
    for (const std::string& other : who)
      if (other != me) v.claims[other] = 0;
    const auto id = ChooseId(range, me, v);
    ASSERT_TRUE(id.has_value()) << me;
    EXPECT_NE(*id, 2u);
    EXPECT_NE(*id, 5u);
    got.insert(*id);
  }
  EXPECT_EQ(got, (std::set<uint32_t>{1, 3, 4, 6}));
  ClaimView v = common;
  for (const std::string& other : who) v.claims[other] = 0;
  EXPECT_EQ(ChooseId(range, "a:7:1", v), 1u);  // the lowest instance, the lowest free id
  EXPECT_EQ(ChooseId(range, "e:7:1", v), 6u);
}

TEST(ChooseId, StandsByWhenEveryIdIsTaken) {
  ClaimView v;
  v.running[1] = "x";
  v.running[2] = "y";
  EXPECT_FALSE(ChooseId({1, 2}, "me", v).has_value());
  v.running.erase(1);  // robot 1 stopped: the spare takes over
  EXPECT_EQ(ChooseId({1, 2}, "me", v), 1u);
  v.claims["a"] = 0;   // a second spare orders first and gets it
  EXPECT_FALSE(ChooseId({1, 2}, "me", v).has_value());
  EXPECT_EQ(ChooseId({1, 2}, "a", v), 1u);
}

TEST(ChooseId, MyOwnStatusOrClaimDoesNotTakeAnIdFromMe) {
  ClaimView v;
  v.running[1] = "me";
  v.claims["me"] = 1;
  EXPECT_EQ(ChooseId({1, 3}, "me", v), 1u);
}

TEST(MustYield, TheLowerInstanceKeepsAnIdTwoChose) {
  ClaimView v;
  v.claims["b"] = 4;
  EXPECT_TRUE(MustYield(4, "c", v));
  EXPECT_FALSE(MustYield(4, "a", v));
  EXPECT_FALSE(MustYield(3, "c", v));
  v.claims["b"] = 0;  // still choosing: no conflict yet
  EXPECT_FALSE(MustYield(4, "c", v));
}

TEST(MustYield, ARunningRobotAlwaysKeepsItsId) {
  ClaimView v;
  v.running[4] = "z";
  EXPECT_TRUE(MustYield(4, "a", v));
  v.running[4] = "a";  // my own status
  EXPECT_FALSE(MustYield(4, "a", v));
}

TEST(StartedBefore, TheOlderStartTimeWinsWhateverTheHostName) {
  EXPECT_TRUE(StartedBefore("zeta:7:100", "alpha:7:200"));
  EXPECT_FALSE(StartedBefore("alpha:7:200", "zeta:7:100"));
  EXPECT_TRUE(StartedBefore("a:1:5", "b:1:5"));  // a tie: as text
  EXPECT_TRUE(StartedBefore("no-start", "z:1:1") == (std::string("no-start") < "z:1:1"));
}

TEST(ClaimantKey, IsStableAndSpreads) {
  EXPECT_EQ(ClaimantKey("host:1:2"), ClaimantKey("host:1:2"));
  EXPECT_NE(ClaimantKey("host:1:2"), ClaimantKey("host:1:3"));
  EXPECT_EQ(ClaimantKey(""), 1469598103934665603ULL);  // FNV-1a's offset basis
}

}  // namespace
}  // namespace shoal::fleet
