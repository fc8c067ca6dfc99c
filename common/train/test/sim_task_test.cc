#include "common/train/sim_task.h"

#include <gtest/gtest.h>

#include "common/control/classic_logic.h"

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

TEST(SimTaskTest, SeekRewardsCoverage) {
  TaskParams p;
  p.task = Task::kSeek;
  p.tests = 5;
  Parked parked;
  Rng a(2);
  const double parked_cost = EvaluateController(parked, p, a);
  EXPECT_GT(parked_cost, 4.0);  // 5-15 m away, covers one cell
}

TEST(SimTaskTest, RejectsBadSteps) {
  TaskParams p;
  p.min_steps = 400;
  p.max_steps = 300;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::train
