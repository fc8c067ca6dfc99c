#include "common/evaluate/evaluate.h"

#include <gtest/gtest.h>

#include <cstdio>

#include <algorithm>
#include <cmath>

#include "common/control/behavior.h"
#include "common/control/classic_logic.h"
#include "common/control/explorers.h"
#include "common/evaluate/ambiguity.h"
#include "common/evaluate/explore.h"
#include "common/memory/memory_ops.h"

namespace shoal::evaluate {
namespace {

sim::Course Rectangle() {
  sim::Course c;
  c.name = "rect";
  c.waypoints = {{0, 30}, {60, 30}, {60, 0}, {0, 0}};
  return c;
}

EvaluationParams TwoLap(uint64_t seed = 1, double noise = 0.0) {
  EvaluationParams p;
  p.course = Rectangle();
  p.sim.sensor_noise = noise;
  p.sim.collisions = false;
  p.seed = seed;
  return p;
}

TEST(Evaluate, ClassicLogicFollowsTheTwoLapCourseThroughEightTurns) {
  sim::SimParams sp;
  control::ClassicLogicController c({}, control::BodyLimits::From(sp));
  const EvaluationResult r = Evaluate(TwoLap(), c);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.turns.size(), 8u);  // four corners a lap, two laps
  EXPECT_LT(r.mean_distance, 4.0);
  EXPECT_EQ(r.lost_events, 0);
  EXPECT_EQ(r.turns_not_realigned, 0);
  for (const auto& t : r.turns) EXPECT_GT(t.max_course_diff, 45.0);  // each corner is a 90-degree turn
  // Two laps of 180 m at 1.2 m/s plus the run-out: about five minutes.
  EXPECT_NEAR(r.duration, 2 * 180 / 1.2, 20.0);
  EXPECT_EQ(r.time.size(), r.distance.size());
}

// Left, right, left... every tick: the worst oscillation there is.
class Dither final : public control::Controller {
 public:
  sim::Action Act(const sim::SensorReading& r) override {
    sim::Action a = inner_.Act(r);
    a.turn += (flip_ = !flip_) ? 0.01 : -0.01;
    return a;
  }
  void Reset() override { flip_ = false; }
  std::string name() const override { return "dither"; }

 private:
  control::ClassicLogicController inner_{{}, control::BodyLimits{1.8, M_PI * 0.02}};
  bool flip_ = false;
};

TEST(Evaluate, OscillationCountsReversalsNearZeroCourseDifference) {
  sim::SimParams sp;
  control::ClassicLogicController classic({}, control::BodyLimits::From(sp));
  Dither dither;
  const EvaluationResult smooth = Evaluate(TwoLap(), classic);
  const EvaluationResult shaky = Evaluate(TwoLap(), dither);
  EXPECT_GT(shaky.turn_reversals_per_min, 10 * std::max(1.0, smooth.turn_reversals_per_min));
  EXPECT_GT(shaky.slope_reversals_per_min, 10 * std::max(1.0, smooth.slope_reversals_per_min));
  // Reversals while far off course are not oscillation: counted only in the band.
  EXPECT_LE(shaky.turn_reversals, static_cast<int>(shaky.in_band_fraction * shaky.duration / sp.dt) + 1);
}

TEST(Evaluate, SameSeedSameResultAndNoiseMakesSeedsDiffer) {
  sim::SimParams sp;
  auto run = [&](uint64_t seed) {
    control::ClassicLogicController c({}, control::BodyLimits::From(sp));
    return Evaluate(TwoLap(seed, 0.05), c);
  };
  const auto a = run(1), b = run(1), c = run(2);
  EXPECT_EQ(a.mean_distance, b.mean_distance);
  EXPECT_EQ(a.turn_reversals, b.turn_reversals);
  EXPECT_NE(a.mean_distance, c.mean_distance);
}

TEST(Evaluate, BehaviorModesAreReported) {
  sim::SimParams sp;
  control::BehaviorController b({}, control::BodyLimits::From(sp), sp.dt);
  const EvaluationResult r = Evaluate(TwoLap(), b);
  EXPECT_TRUE(r.completed);
  double total = 0;
  for (const auto& [mode, f] : r.mode_fractions) total += f;
  EXPECT_NEAR(total, 1.0, 1e-9);
  EXPECT_GT(r.mode_fractions.at("follow"), 0.0);
}

TEST(Evaluate, BadParametersAreRefused) {
  EvaluationParams p = TwoLap();
  p.align_deg = 0;
  sim::SimParams sp;
  control::ClassicLogicController c({}, control::BodyLimits::From(sp));
  EXPECT_THROW(Evaluate(p, c), std::invalid_argument);
}

// Figs 5.1-5.3: the purposeful explorer stays near the source, driving in,
// past and back; the random drive and the pattern wander off into the range
// where the ears hear the same. Medians over seeds, since any one drive can be
// lucky. (At full turn rate the purposeful robot spun round the source at
// 0.7 m, in the zone all the time; at its default 0.7 it drives through. In
// this test's drives: purposeful 82 %, random 43 %.)
TEST(Explore, PurposefulButRandomStaysInTheInformationRichZone) {
  sim::SimParams sp;
  sp.collisions = false;
  const control::BodyLimits body = control::BodyLimits::From(sp);
  auto median_in_zone = [&](const std::string& kind) {
    std::vector<double> f;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      ExploreParams p;
      p.sim = sp;
      p.seed = seed;
      std::unique_ptr<control::Controller> c;
      Rng rng = Rng::Derive(seed, 1);
      if (kind == "random") c = std::make_unique<control::RandomExplorer>(control::ExplorerParams{}, body, sp.dt, rng);
      if (kind == "pattern") c = std::make_unique<control::PatternExplorer>(control::ExplorerParams{}, body, sp.dt, rng);
      if (kind == "purposeful") c = std::make_unique<control::PurposefulRandomExplorer>(control::ExplorerParams{}, body, rng);
      const ExploreResult r = Explore(p, *c);
      EXPECT_EQ(r.pairs.size(), 5000u);
      f.push_back(r.in_zone_fraction);
    }
    std::sort(f.begin(), f.end());
    return f[2];
  };
  const double purposeful = median_in_zone("purposeful");
  EXPECT_GT(purposeful, 0.6);
  EXPECT_GT(purposeful, 1.5 * median_in_zone("random"));
  EXPECT_GT(purposeful, 2 * median_in_zone("pattern"));
}

// The dissertation's cue to go straight is both ears gaining. Turning at full rate, the
// ear that swings away from a source ahead loses faster than the drive brings
// it in, so the robot never settles on a straight approach; at the default
// turn it does, and the memory holds long straight runs towards the source.
TEST(Explore, PurposefulExplorerDrivesStraightInOnlyWhenItTurnsSlowEnough) {
  sim::SimParams sp;
  sp.collisions = false;
  const control::BodyLimits body = control::BodyLimits::From(sp);
  auto straight_approaches = [&](double turn_fraction) {
    int runs = 0;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      ExploreParams p;
      p.sim = sp;
      p.seed = seed;
      control::ExplorerParams ex;
      ex.purposeful_turn_fraction = turn_fraction;
      control::PurposefulRandomExplorer c(ex, body, Rng::Derive(seed, 1));
      const auto pairs = Explore(p, c).pairs;
      // Runs of >= 16 straight pairs (the dissertation's shortest usable run) over which the level rose.
      for (size_t i = 0; i < pairs.size();) {
        size_t j = i;
        while (j < pairs.size() && pairs[j].action == 0) ++j;
        if (j - i >= 16 && pairs[j - 1].intensity > pairs[i].intensity) ++runs;
        i = std::max(j, i + 1);
      }
    }
    return runs;
  };
  const int slow = straight_approaches(control::ExplorerParams{}.purposeful_turn_fraction);
  const int full = straight_approaches(1.0);
  std::printf("straight approaches of >= 16 pairs in 3 x 100 s: %d at the default turn, %d at full rate\n", slow, full);
  EXPECT_GE(slow, 20);           // 29 measured
  EXPECT_GE(slow, 5 * full + 1);  // 3 measured at full rate
}

// A robot that never turns right: its memory has no right turn and no hole
// (every tick recorded), and it still turns left and finds the source.
TEST(Explore, APurposefulExplorerWithoutRightTurnsLeavesAWholeMemory) {
  sim::SimParams sp;
  sp.collisions = false;
  ExploreParams p;
  p.sim = sp;
  control::ExplorerParams ex;
  ex.no_right_turns = true;
  control::PurposefulRandomExplorer c(ex, control::BodyLimits::From(sp), Rng::Derive(1, 1));
  const ExploreResult r = Explore(p, c);
  size_t left = 0, right = 0;
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    EXPECT_EQ(r.pairs[i].tick, i);
    left += r.pairs[i].action < 0;
    right += r.pairs[i].action > 0;
  }
  EXPECT_EQ(right, 0u);
  EXPECT_GT(left, r.pairs.size() / 10);
  ex.no_right_turns = false;
  control::PurposefulRandomExplorer both(ex, control::BodyLimits::From(sp), Rng::Derive(1, 1));
  right = 0;
  for (const auto& q : Explore(p, both).pairs) right += q.action > 0;
  EXPECT_GT(right, 0u);
  // The random explorer takes it too; the pattern explorer, whose pattern says how it turns, refuses it.
  ex.no_right_turns = true;
  control::RandomExplorer random(ex, control::BodyLimits::From(sp), sp.dt, Rng::Derive(1, 1));
  right = 0;
  for (const auto& q : Explore(p, random).pairs) right += q.action > 0;
  EXPECT_EQ(right, 0u);
  EXPECT_THROW(control::PatternExplorer(ex, control::BodyLimits::From(sp), sp.dt, Rng(1)), std::invalid_argument);
}

TEST(Explore, RecordsEveryTicksPairWithItsPose) {
  sim::SimParams sp;
  ExploreParams p;
  p.sim = sp;
  p.seconds = 2;
  control::PurposefulRandomExplorer e({}, control::BodyLimits::From(sp), Rng(1));
  const ExploreResult r = Explore(p, e);
  ASSERT_EQ(r.pairs.size(), 100u);
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    EXPECT_EQ(r.pairs[i].tick, i);
    EXPECT_TRUE(r.pairs[i].has_pose);
    EXPECT_DOUBLE_EQ(r.pairs[i].intensity, 0.5 * (r.pairs[i].left + r.pairs[i].right));
  }
}

TEST(Ambiguity, ClassicLogicIsFooledTheBehaviorControllerTurnsRound) {
  AmbiguityParams p;
  const control::BodyLimits body = control::BodyLimits::From(p.sim);
  const auto classic = RunAmbiguity(p, [&] { return std::make_unique<control::ClassicLogicController>(control::ClassicLogicParams{}, body); });
  const auto behavior = RunAmbiguity(p, [&] { return std::make_unique<control::BehaviorController>(control::BehaviorParams{}, body, p.sim.dt); });
  ASSERT_EQ(classic.size(), 2u);
  for (const auto& r : classic) {
    // The source passes between the ears, 0.5 m x cos 45 deg ahead of the centre.
    EXPECT_NEAR(r.pass_time, (p.start_distance - 0.5 * std::cos(M_PI / 4)) / r.speed, 1e-12);
    EXPECT_FALSE(r.followed) << r.speed;
    EXPECT_EQ(r.turned_before_pass_deg, 0.0);  // equal ears the whole way in
    EXPECT_TRUE(r.symmetric);
    EXPECT_FALSE(r.resolved());
    EXPECT_GT(r.final_bearing_deg, 170.0);     // still facing where the source came from
  }
  // Fast: the fall after the pass is steep enough to start a search, which
  // finds the source behind. (Slow is reported by `shoal evaluate
  // --ambiguity`, not asserted: whether it follows depends on search_drop.)
  EXPECT_TRUE(behavior[1].followed);
  EXPECT_GT(behavior[1].follow_delay, 0.0);
  EXPECT_LT(behavior[1].final_bearing_deg, p.follow_deg);
  EXPECT_TRUE(behavior[1].resolved());  // it held still until the pass
}

// A controller that wags left and right hears the pass lopsided: it may end
// up facing the source, but it never met the ambiguity, so it resolved nothing.
class Wagging final : public control::Controller {
 public:
  sim::Action Act(const sim::SensorReading& r) override {
    if (r.left != r.right) return {r.left > r.right ? 0.05 : -0.05, 0};  // toward the louder ear
    return {(ticks_++ % 2) ? 0.05 : -0.05, 0};
  }
  void Reset() override { ticks_ = 0; }
  std::string name() const override { return "wagging"; }

 private:
  uint64_t ticks_ = 0;
};

TEST(Ambiguity, AWaggingControllerDoesNotCountAsResolvingIt) {
  AmbiguityParams p;
  p.speeds = {1.5};
  const auto runs = RunAmbiguity(p, [] { return std::make_unique<Wagging>(); });
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_GT(runs[0].approach_off_deg, p.symmetric_deg);
  EXPECT_FALSE(runs[0].symmetric);
  EXPECT_TRUE(runs[0].followed);  // it does end up facing the source...
  EXPECT_FALSE(runs[0].resolved());  // ...but never met the ambiguity
}

// Turns asked for during the warm-up are not made: a controller that turns
// only then stays facing the source, and the pass is symmetric.
class TurnsAtFirst final : public control::Controller {
 public:
  sim::Action Act(const sim::SensorReading&) override { return {ticks_++ < 10 ? 0.05 : 0.0, 0}; }
  void Reset() override { ticks_ = 0; }
  std::string name() const override { return "turns-at-first"; }

 private:
  uint64_t ticks_ = 0;
};

TEST(Ambiguity, TheWarmUpHoldsTheRobotAndMayNotReachTheLastMetre) {
  AmbiguityParams p;
  p.speeds = {1.5};
  const auto runs = RunAmbiguity(p, [] { return std::make_unique<TurnsAtFirst>(); });
  EXPECT_EQ(runs[0].turned_before_pass_deg, 0.0);
  EXPECT_TRUE(runs[0].symmetric);
  p.warm_up = 0;  // now the same turns are made
  EXPECT_GT(RunAmbiguity(p, [] { return std::make_unique<TurnsAtFirst>(); })[0].turned_before_pass_deg, 20.0);
  // Held into the last metre (8 - 0.354 - 1 m at 1.5 m/s = 4.43 s), every
  // pass would be symmetric: refused, even where rounding to ticks decides.
  p.warm_up = 4.42;
  EXPECT_NO_THROW(p.Validate());
  p.warm_up = 4.431;  // 222 ticks = 4.44 s
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p.warm_up = 0.5;
  p.start_distance = 1.2;  // inside the ears' line plus the last metre
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

// The ambiguity's situation as a memory: a robot that may only turn, and a
// source driving straight past it from random bearings.
TEST(Explore, APassingSourceDrivesPastARobotThatOnlyTurns) {
  ExploreParams p;
  p.sim.collisions = false;
  p.source = SourceMotion::kPassing;
  p.seconds = 60;
  control::PurposefulRandomExplorer e({}, control::BodyLimits::From(p.sim), Rng(1));
  const ExploreResult r = Explore(p, e);
  ASSERT_EQ(r.pairs.size(), 3000u);
  int close_passes = 0;
  bool was_close = false;
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    EXPECT_EQ(r.pairs[i].x, r.pairs[0].x);  // it never moves
    EXPECT_EQ(r.pairs[i].y, r.pairs[0].y);
    EXPECT_EQ(r.pairs[i].speed, 0.0);
    const double d = sim::Distance(r.source_path[i], {r.pairs[i].x, r.pairs[i].y});
    EXPECT_LE(d, std::hypot(p.passing.half_length, p.passing.max_offset) + p.passing.max_speed * p.sim.dt);
    const bool close = d <= p.passing.max_offset + 0.05;
    close_passes += close && !was_close;
    was_close = close;
  }
  // 10 m passes at 0.2-1.5 m/s in 60 s: several, each within the offset.
  EXPECT_GE(close_passes, 4);
  p.passing.max_speed = 5;  // faster than any robot
  EXPECT_THROW(Explore(p, e), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::evaluate
