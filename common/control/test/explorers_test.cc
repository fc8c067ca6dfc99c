#include "common/control/explorers.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/control/make_controller.h"

namespace shoal::control {
namespace {

const BodyLimits kBody{1.8, M_PI * 0.02};

int8_t ActionOf(const sim::Action& a) { return a.turn > 0 ? -1 : a.turn < 0 ? 1 : 0; }

TEST(PurposefulRandom, FollowsTheDissertationsPseudoCode) {
  PurposefulRandomExplorer e({}, kBody, Rng(7));
  // Both ears gain and agree within 5 %: straight.
  EXPECT_EQ(ActionOf(e.Act({1.0, 1.04})), 0);
  // Hold whatever is current while one ear gains.
  // (Force a current turn: the next step loses on both ears, so it draws at random
  // until it draws a turn; then gains on one ear keep it.)
  int8_t drawn = 0;
  double level = 1.0;
  for (int i = 0; i < 50 && drawn == 0; ++i) {
    level *= 0.9;
    drawn = ActionOf(e.Act({level, level}));
  }
  ASSERT_NE(drawn, 0);
  EXPECT_EQ(ActionOf(e.Act({level * 1.2, level * 0.5})), drawn);  // left gains
  EXPECT_EQ(ActionOf(e.Act({level * 1.1, level * 0.6})), drawn);  // right gains
  // Both gain but 10 % apart: one gains, so keep the turn.
  EXPECT_EQ(ActionOf(e.Act({level * 1.3, level * 1.43})), drawn);
  // Both gain within 5 %: straight again.
  EXPECT_EQ(ActionOf(e.Act({level * 1.5, level * 1.52})), 0);
}

TEST(PurposefulRandom, RandomChoicesComeFromTheGivenGeneratorOnly) {
  auto run = [](uint64_t seed) {
    PurposefulRandomExplorer e({}, kBody, Rng(seed));
    std::vector<int8_t> a;
    double level = 1.0;
    for (int i = 0; i < 300; ++i) a.push_back(ActionOf(e.Act({level *= 0.999, level})));  // always losing
    return a;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
  std::array<int, 3> counts{};
  for (int8_t x : run(3)) ++counts[static_cast<size_t>(x + 1)];
  for (int c : counts) EXPECT_GT(c, 60);  // about a third each
}

// The purposeful explorer turns at its own fraction of the body's rate (0.7
// by default); the random drive and the pattern at turn_fraction (1.0).
TEST(Explorers, ThePurposefulOneTurnsAtItsOwnRate) {
  ExplorerParams p;
  p.pattern = "L1";
  PatternExplorer pattern(p, kBody, 0.02, Rng(1));
  EXPECT_DOUBLE_EQ(pattern.Act({}).turn, kBody.max_turn_per_step);
  p.turn_fraction = 0.5;
  PatternExplorer slow(p, kBody, 0.02, Rng(1));
  EXPECT_DOUBLE_EQ(slow.Act({}).turn, 0.5 * kBody.max_turn_per_step);
  PurposefulRandomExplorer purposeful(p, kBody, Rng(7));
  double level = 1.0, turn = 0;
  for (int i = 0; i < 50 && turn == 0; ++i) turn = purposeful.Act({level *= 0.9, level}).turn;  // losing: draws until a turn
  EXPECT_DOUBLE_EQ(std::abs(turn), 0.7 * kBody.max_turn_per_step);
  p.purposeful_turn_fraction = 0;
  EXPECT_THROW(PurposefulRandomExplorer(p, kBody, Rng(7)), std::invalid_argument);
}

TEST(Pattern, ParsesAndLoopsItsSteps) {
  ExplorerParams p;
  p.pattern = "S0.1 L0.04 R0.06";
  PatternExplorer e(p, kBody, 0.02, Rng(1));
  std::vector<int8_t> a;
  for (int i = 0; i < 20; ++i) a.push_back(ActionOf(e.Act({})));
  const std::vector<int8_t> want = {0, 0, 0, 0, 0, -1, -1, 1, 1, 1, 0, 0, 0, 0, 0, -1, -1, 1, 1, 1};
  EXPECT_EQ(a, want);
  EXPECT_THROW(ParsePattern("S4 X1"), std::invalid_argument);
  EXPECT_THROW(ParsePattern("S-1"), std::invalid_argument);
  EXPECT_THROW(ParsePattern(""), std::invalid_argument);
}

TEST(RandomExplorer, HoldsEachActionBetweenTheBounds) {
  ExplorerParams p;
  p.random_min_hold = 0.2;
  p.random_max_hold = 0.4;
  RandomExplorer e(p, kBody, 0.02, Rng(5));
  int run = 1, shortest = 1 << 30, runs = 0, ticks = 0;
  int8_t last = ActionOf(e.Act({}));
  for (int i = 0; i < 3000; ++i) {
    const int8_t a = ActionOf(e.Act({}));
    if (a == last) {
      ++run;
    } else {
      if (runs > 0) shortest = std::min(shortest, run), ticks += run;  // the first run may be cut
      ++runs;
      run = 1;
    }
    last = a;
  }
  EXPECT_GE(shortest, 10);  // never shorter than the 0.2 s hold
  // Holds average 15 ticks and a new draw repeats the action 1/3 of the
  // time, so a run of one action averages 22.5 ticks.
  const double mean = static_cast<double>(ticks) / (runs - 1);
  EXPECT_GT(mean, 17.0);
  EXPECT_LT(mean, 28.0);
}

TEST(MakeController, NamesEveryKindAndRefusesOthers) {
  for (const char* k : {"classic", "behavior", "random", "pattern", "purposeful"}) {
    const ControllerSpec s = ParseControllerSpec(k);
    EXPECT_EQ(MakeController(s, kBody, 0.02, {}, Rng(1))->name(), k);
  }
  EXPECT_THROW(ParseControllerSpec("braitenberg"), std::runtime_error);
  EXPECT_THROW(ParseControllerSpec("network:/no/such/net.pb"), std::runtime_error);
}

}  // namespace
}  // namespace shoal::control
