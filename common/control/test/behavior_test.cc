#include "common/control/behavior.h"

#include <gtest/gtest.h>

#include "common/control/classic_logic.h"
#include "common/sim/world.h"

namespace shoal::control {
namespace {

TEST(Behavior, FollowsLikeClassicLogicWhenTheSoundIsStrongAndSteady) {
  sim::SimParams sp;
  BehaviorController b({}, BodyLimits::From(sp), sp.dt);
  ClassicLogicController c({}, BodyLimits::From(sp));
  sim::Action a{};
  for (int i = 0; i < 100; ++i) a = b.Act({0.9, 0.5});
  EXPECT_EQ(b.mode(), BehaviorController::Mode::kFollow);
  EXPECT_EQ(a.turn, c.Act({0.9, 0.5}).turn);
  EXPECT_GT(a.turn, 0);  // louder on the left: turn left
}

TEST(Behavior, WeakSoundHandsFollowToSeekWithANarrowerZone) {
  sim::SimParams sp;
  BehaviorParams p;
  BehaviorController b(p, BodyLimits::From(sp), sp.dt);
  // 10 % apart: inside follow's 20 % zone, outside seek's.
  sim::Action a{};
  for (int i = 0; i < 100; ++i) a = b.Act({0.05, 0.045});
  EXPECT_EQ(b.mode(), BehaviorController::Mode::kSeek);
  EXPECT_GT(a.turn, 0);
}

// The front/back ambiguity of §4.2.1: a robot driving straight away from a
// source behind it hears equal ears and classic logic never turns. The
// behavior controller notices the sound falling, searches, and comes back.
double DistanceAfter(Controller& c, double seconds, uint64_t* searches = nullptr) {
  sim::SimParams sp;
  sp.collisions = false;
  std::vector<sim::RobotState> robots(2);
  robots[0].pos = {0, 0};
  robots[1].pos = {2, 0};
  robots[1].heading = 0;  // facing away from the source at the origin
  sim::World w(sp, robots);
  const auto steps = static_cast<int>(seconds / sp.dt);
  for (int k = 0; k < steps; ++k) {
    const sim::Action acts[2] = {{0, 0}, c.Act(w.Hear(1, 0))};
    w.Step(acts);
  }
  if (searches) *searches = dynamic_cast<BehaviorController&>(c).searches();
  return sim::Distance(w.robot(0).pos, w.robot(1).pos);
}

TEST(Behavior, SearchSolvesTheFrontBackAmbiguityThatFoolsClassicLogic) {
  sim::SimParams sp;
  ClassicLogicController classic({}, BodyLimits::From(sp));
  BehaviorController behavior({}, BodyLimits::From(sp), sp.dt);
  const double classic_d = DistanceAfter(classic, 20);
  uint64_t searches = 0;
  const double behavior_d = DistanceAfter(behavior, 20, &searches);
  EXPECT_GT(classic_d, 30.0);  // drove straight away
  EXPECT_GE(searches, 1u);
  EXPECT_LT(behavior_d, 3.0);  // turned round and closed in
  EXPECT_GT(behavior.ticks_in_mode()[2], 0u);
}

TEST(Behavior, SearchTurnsInPlaceAndHoldOffStopsAnImmediateRepeat) {
  sim::SimParams sp;
  BehaviorParams p;
  BehaviorController b(p, BodyLimits::From(sp), sp.dt);
  // A steady sound, then a steep fall: search starts, turning in place.
  for (int i = 0; i < 60; ++i) b.Act({1.0, 1.0});
  sim::Action a{};
  for (int i = 0; i < 60 && b.mode() != BehaviorController::Mode::kSearch; ++i) a = b.Act({0.2, 0.2});
  ASSERT_EQ(b.mode(), BehaviorController::Mode::kSearch);
  a = b.Act({0.2, 0.2});
  EXPECT_EQ(a.speed, 0);
  EXPECT_GT(a.turn, 0);
  // Constant sound all round: the search ends (one turn and back) in seek.
  int steps = 0;
  while (b.mode() == BehaviorController::Mode::kSearch && steps < 2000) b.Act({0.2, 0.2}), ++steps;
  EXPECT_EQ(b.mode(), BehaviorController::Mode::kSeek);
  EXPECT_GT(steps, static_cast<int>(2 * M_PI / sp.max_turn_per_step()) - 2);
  // Falling again at once: no second search inside the hold-off.
  for (int i = 0; i < 100; ++i) b.Act({0.2 * std::pow(0.97, i), 0.2 * std::pow(0.97, i)});
  EXPECT_EQ(b.searches(), 1u);
}

TEST(Behavior, BadParametersAreRefused) {
  BehaviorParams p;
  p.search_drop = 0.05;  // below seek_drop
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::control
