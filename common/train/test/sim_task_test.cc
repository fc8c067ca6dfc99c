#include "common/train/sim_task.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/control/classic_logic.h"
#include "common/control/network_controller.h"
#include "common/train/vector_lanes.h"

namespace shoal::train {
namespace {

// A controller that never moves: the leader drives away from it.
class Parked final : public control::Controller {
 public:
  sim::Action Act(const sim::SensorReading&) override { return {0, 0}; }
  std::string name() const override { return "parked"; }
};

TEST(SimTaskTest, FollowingBeatsStandingStill) {
  TaskParams p;
  p.tests = 20;
  Parked parked;
  control::ClassicLogicController classic({}, control::BodyLimits::From(p.sim));
  Rng a(1), b(1);
  const double still = EvaluateController(parked, p, a);
  const double follows = EvaluateController(classic, p, b);
  EXPECT_GT(still, 1.5);
  EXPECT_LT(follows, still);
}

TEST(SimTaskTest, EvaluationIsAFunctionOfTheSeed) {
  TaskParams p;
  Rng r(3);
  const nn::Network net = nn::Network::Random(nn::NetworkShape{}, r);
  Rng a(7), b(7), c(8);
  EXPECT_EQ(EvaluateNetwork(net, p, a), EvaluateNetwork(net, p, b));
  EXPECT_NE(EvaluateNetwork(net, p, a), EvaluateNetwork(net, p, c));
}

TEST(SimTaskTest, GenomeNetworkRoundTrip) {
  Rng r(5);
  const nn::Network net = nn::Network::Random(nn::NetworkShape{}, r);
  EXPECT_TRUE(GenomeToNetwork(NetworkToGenome(net), net.shape()) == net);
}

TEST(SimTaskTest, GrowingAFollowerImprovesAndIgnoresThreadCount) {
  TrainParams p;
  p.ga.population = 20;
  p.ga.generations = 25;
  p.ga.seed = 4;
  p.task.tests = 2;
  ThreadPool one(1), two(2);
  const TrainResult a = GrowController(p, one);
  const TrainResult b = GrowController(p, two);
  EXPECT_TRUE(a.best == b.best);
  EXPECT_EQ(a.ga.history.back().mean, b.ga.history.back().mean);
  // Judge on fresh tests, not on the (lucky) training score.
  TaskParams check = p.task;
  check.tests = 40;
  Rng r(99);
  const nn::Network random = nn::Network::Random(p.shape, r);
  Rng v1(123), v2(123);
  EXPECT_LT(EvaluateNetwork(a.best, check, v1), 1.2);
  EXPECT_LT(EvaluateNetwork(a.best, check, v1), EvaluateNetwork(random, check, v2));
}

// With libm's turns, the lane-stepped network path must give exactly what a
// NetworkController driven through a World gives, for every task, noise, test
// count and lane count: that checks every other part of its stepping (draw
// order, ears, actions, tallies). With its own inline turns (the default, the
// GA's fitness), the same to 1e-12: a last-bit heading difference now and then.
void ExpectBatchedNetworksMatchTheWorld(bool libm_turns, double tolerance, int* exact, int* total) {
  for (Task task : {Task::kFollow, Task::kSeek}) {
    for (double noise : {0.0, 0.05}) {
      for (int inputs : {2, 3}) {
        TaskParams p;
        if (task == Task::kFollow && inputs == 3) p.keep_distance = 1.3;  // a distance band
        if (task == Task::kFollow && inputs == 2 && noise > 0) p.start_distance_max = 12;  // far starts
        p.stepping = libm_turns ? LaneStepping::kLibmTurns : LaneStepping::kInlineTurns;
        p.task = task;
        p.sim.sensor_noise = noise;
        p.tests = 2;
        p.min_steps = 50;
        p.max_steps = 400;  // lanes finish at different steps
        nn::NetworkShape shape;
        shape.inputs = inputs;
        Rng r(11);
        std::vector<nn::Network> nets;
        for (int i = 0; i < 7; ++i) nets.push_back(nn::Network::Random(shape, r));
        std::vector<const nn::Network*> lanes;
        std::vector<Rng> rngs;
        for (int i = 0; i < 7; ++i) {
          ASSERT_TRUE(Batchable(nets[i], p));
          lanes.push_back(&nets[i]);
          rngs.push_back(Rng::Derive(5, 0, static_cast<uint64_t>(i)));
        }
        std::vector<double> batched(7);
        EvaluateNetworks(lanes, p, rngs, batched);
        for (int i = 0; i < 7; ++i) {
          std::shared_ptr<const nn::Network> view(&nets[i], [](const nn::Network*) {});
          control::NetworkController c(view, control::BodyLimits::From(p.sim));
          Rng alone = Rng::Derive(5, 0, static_cast<uint64_t>(i));
          const double world = EvaluateController(c, p, alone);
          EXPECT_NEAR(batched[i], world, tolerance * world)
              << "task " << static_cast<int>(task) << " noise " << noise << " inputs " << inputs << " net " << i;
          *exact += batched[i] == world;
          ++*total;
        }
      }
    }
  }
}

TEST(SimTaskTest, BatchedNetworksWithLibmTurnsMatchTheWorldBitForBit) {
  int exact = 0, total = 0;
  ExpectBatchedNetworksMatchTheWorld(true, 0.0, &exact, &total);
  EXPECT_EQ(exact, total);
}

TEST(SimTaskTest, BatchedNetworksWithInlineTurnsDriftFromTheWorldOnlyInTheLastBits) {
  int exact = 0, total = 0;
  // 1e-12 is what this fixture's seeds show (differences of about 2e-16), not
  // a bound: over a long test a last-bit difference can grow.
  ExpectBatchedNetworksMatchTheWorld(false, 1e-12, &exact, &total);
  // Most headings come out the same bits (54 of 56 scores when written).
  EXPECT_GE(exact, total / 2);
}

// Lanes whose networks differ in shape take one forward call each instead of
// one for all; the scores must still be a World's.
TEST(SimTaskTest, BatchedNetworksOfMixedShapesMatchTheWorldBitForBit) {
  TaskParams p;
  p.stepping = LaneStepping::kLibmTurns;
  p.tests = 2;
  p.min_steps = 50;
  p.max_steps = 300;
  Rng r(17);
  std::vector<nn::Network> nets;
  for (int i = 0; i < 6; ++i) {
    nn::NetworkShape shape;
    shape.inputs = 2 + i % 2;
    shape.hidden = 3 + i % 3;
    nets.push_back(nn::Network::Random(shape, r));
  }
  std::vector<const nn::Network*> lanes;
  std::vector<Rng> rngs;
  for (size_t i = 0; i < nets.size(); ++i) {
    ASSERT_TRUE(Batchable(nets[i], p));
    lanes.push_back(&nets[i]);
    rngs.push_back(Rng::Derive(8, 0, i));
  }
  std::vector<double> batched(nets.size());
  EvaluateNetworks(lanes, p, rngs, batched);
  for (size_t i = 0; i < nets.size(); ++i) {
    std::shared_ptr<const nn::Network> view(&nets[i], [](const nn::Network*) {});
    control::NetworkController c(view, control::BodyLimits::From(p.sim));
    Rng alone = Rng::Derive(8, 0, i);
    EXPECT_EQ(batched[i], EvaluateController(c, p, alone)) << "net " << i;
  }
}

TEST(SimTaskTest, LaneCountNeverChangesAGrownNetwork) {
  TrainParams p;
  p.ga.population = 13;
  p.ga.generations = 6;
  p.ga.seed = 9;
  ThreadPool pool(2);
  p.lanes = 1;
  const TrainResult a = GrowController(p, pool);
  p.lanes = 5;
  const TrainResult b = GrowController(p, pool);
  EXPECT_TRUE(a.best == b.best);
  EXPECT_EQ(a.ga.history.back().mean, b.ga.history.back().mean);
}

TEST(SimTaskTest, SeekRewardsCoverage) {
  TaskParams p;
  p.task = Task::kSeek;
  p.tests = 5;
  Parked parked;
  Rng a(2);
  const double parked_cost = EvaluateController(parked, p, a);
  EXPECT_GT(parked_cost, 4.0);  // 5-15 m away, covers one cell
}

// Turns hard one way, then the other, every step: all chatter.
class Flipping final : public control::Controller {
 public:
  sim::Action Act(const sim::SensorReading&) override {
    sign_ = -sign_;
    return {sign_ * 0.05, 1.0};
  }
  void Reset() override { sign_ = 1; }
  std::string name() const override { return "flipping"; }

 private:
  double sign_ = 1;
};

TEST(SimTaskTest, AReversalPenaltyChargesEachFlipOfTheTurnAndNothingElse) {
  TaskParams plain;
  plain.tests = 3;
  TaskParams smooth = plain;
  smooth.reversal_penalty = 0.1;
  Flipping flipping;
  Parked parked;
  Rng a(4), b(4), c(4), d(4);
  const double flips = EvaluateController(flipping, smooth, a) - EvaluateController(flipping, plain, b);
  // Every step after a test's first reverses: 50 a second at dt 0.02.
  EXPECT_NEAR(flips, 0.1 * 50, 0.1 * 50 / plain.min_steps + 1e-9);
  EXPECT_EQ(EvaluateController(parked, smooth, c), EvaluateController(parked, plain, d));  // never turns
  Rng r(3);
  const nn::Network net = nn::Network::Random(nn::NetworkShape{}, r);
  EXPECT_TRUE(Batchable(net, plain));
  EXPECT_FALSE(Batchable(net, smooth));  // scored in a World
  smooth.sibling_pair = true;
  EXPECT_THROW(smooth.Validate(), std::invalid_argument);
  smooth.sibling_pair = false;
  smooth.reversal_penalty = -1;
  EXPECT_THROW(smooth.Validate(), std::invalid_argument);
}

// The band charges only the steps closer than keep_distance, by the weight
// times the shortfall. A follower that stays put 1 m behind the leader of
// these seeds' tests never comes closer than 0.9 m (a leader could turn
// back toward it; these do not).
TEST(SimTaskTest, ADistanceBandChargesOnlyTheStepsTooClose) {
  TaskParams plain;
  plain.tests = 3;
  Parked parked;
  TaskParams near = plain, far = plain;
  near.keep_distance = 0.9;
  far.keep_distance = 5;
  Rng a(6), b(6), c(6), d(6);
  const double base = EvaluateController(parked, plain, a);
  EXPECT_EQ(EvaluateController(parked, near, b), base);
  const double banded = EvaluateController(parked, far, c);
  EXPECT_GT(banded, base);
  far.too_close_weight = 8;  // twice the default weight: twice the extra cost
  EXPECT_NEAR(EvaluateController(parked, far, d) - base, 2 * (banded - base), 1e-9);
  EXPECT_EQ(CostKind(plain), "mean distance to leader, m");
  EXPECT_EQ(CostKind(far), "mean distance to leader, each step closer than 5 m costing 8x the shortfall more, m");
  EXPECT_TRUE(CostIsDistance(plain));
  EXPECT_FALSE(CostIsDistance(far));
  far.keep_distance = -1;
  EXPECT_THROW(far.Validate(), std::invalid_argument);
  far.keep_distance = 1.3;
  far.task = Task::kSeek;
  EXPECT_THROW(far.Validate(), std::invalid_argument);
}

TEST(SimTaskTest, AStartDistanceRangeDrawsEachTestsDistanceAndLeavesFixedStartsAlone) {
  TaskParams fixed;
  TaskParams far = fixed;
  far.start_distance_max = 20;
  far.Validate();
  double lo = 1e9, hi = 0;
  Rng a(3);
  for (int i = 0; i < 2000; ++i) {
    const TestStart t = DrawStart(far, a);
    const double d = std::hypot(t.follower.pos.x - t.leader.pos.x, t.follower.pos.y - t.leader.pos.y);
    ASSERT_GE(d, 1.0 - 1e-9);
    ASSERT_LE(d, 20.0 + 1e-9);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_LT(lo, 1.2);
  EXPECT_GT(hi, 19.8);
  // Its order: heading, heading jitter, distance, steps.
  Rng e(5), f(5);
  const TestStart s = DrawStart(far, e);
  const double heading = f.Uniform(-M_PI, M_PI);
  f.Uniform(-far.start_heading_jitter, far.start_heading_jitter);
  const double distance = f.Uniform(1.0, 20.0);
  EXPECT_DOUBLE_EQ(s.follower.pos.x, -distance * std::cos(heading));
  EXPECT_EQ(s.steps, far.min_steps + static_cast<int>(f.UniformInt(static_cast<uint32_t>(far.max_steps - far.min_steps + 1))));
  // Off, the draws are the dissertation's: 1 m, and the generator where the
  // fixed start always left it (the range's draw is made only when asked).
  Rng c(3), d(3);
  const TestStart t = DrawStart(fixed, c);
  EXPECT_NEAR(std::hypot(t.follower.pos.x, t.follower.pos.y), 1.0, 1e-12);
  d.Uniform(-M_PI, M_PI);
  d.Uniform(-fixed.start_heading_jitter, fixed.start_heading_jitter);
  d.UniformInt(static_cast<uint32_t>(fixed.max_steps - fixed.min_steps + 1));
  EXPECT_EQ(c.NextU64(), d.NextU64());
  TaskParams bad = fixed;
  bad.start_distance_max = 0.5;  // below start_distance
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad.start_distance_max = 5;
  bad.sibling_pair = true;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(SimTaskTest, RejectsBadSteps) {
  TaskParams p;
  p.min_steps = 400;
  p.max_steps = 300;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::train
