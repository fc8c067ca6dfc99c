#include "common/observer/observe.h"

#include <gtest/gtest.h>

#include "common/control/classic_logic.h"
#include "common/observer/test/small_line.h"

namespace shoal::observer {
namespace {

using fixtures::Classic;
using fixtures::SmallLine;

TEST(CrossingsTest, ARateThatStaysAboveCountsOnce) {
  const std::vector<float> s = {0, 0.2f, 0.3f, 0.1f, 0.25f, 0.25f, 0};
  EXPECT_EQ(Crossings(s, 0, s.size(), 0.15), 2);
  EXPECT_EQ(Crossings(s, 0, s.size(), 0.28), 1);
  EXPECT_EQ(Crossings(s, 3, s.size(), 0.15), 1);
  EXPECT_EQ(Crossings(s, 0, s.size(), 0.5), 0);
}

TEST(CalibrateThresholdTest, TheLowestThresholdWithinTheAllowedAlarms) {
  DetectionRun a, b;
  a.surprise_rate = {0, 0.1f, 0, 0.3f, 0};
  b.surprise_rate = {0, 0.2f, 0, 0.05f, 0};
  const double none = CalibrateThreshold({a, b}, 0);
  EXPECT_GE(none, 0.3);
  EXPECT_LT(none, 0.31);
  const double one = CalibrateThreshold({a, b}, 1);  // only a's 0.3 may cross
  EXPECT_GE(one, 0.2);
  EXPECT_LT(one, 0.21);
}

TEST(DetectionTest, AFouledEarRaisesTheSurpriseRateOverWhatTheSameRunWithoutItReached) {
  const DetectionParams p = SmallLine();
  sim::LeaderPlan plan;  // the random autopilot
  DetectionRun quiet = RunDetection(p, plan, Classic(p.formation.sim), 3, false);
  DetectionRun fault = RunDetection(p, plan, Classic(p.formation.sim), 3, true);
  EXPECT_FALSE(quiet.fault);
  EXPECT_TRUE(fault.fault);
  EXPECT_DOUBLE_EQ(fault.fault_at_s, 110);
  EXPECT_GT(quiet.clusters, 0u);
  // Identical until the fault: the same seed, the same robot.
  ASSERT_EQ(quiet.surprise_rate.size(), fault.surprise_rate.size());
  for (size_t i = 0; i < fault.fault_index; ++i) ASSERT_EQ(quiet.surprise_rate[i], fault.surprise_rate[i]) << i;
  // The threshold from other seeds' runs without the fault, as the study sets it.
  std::vector<DetectionRun> calibration;
  for (uint64_t seed : {4, 5, 6}) calibration.push_back(RunDetection(p, plan, Classic(p.formation.sim), seed, false));
  const double threshold = CalibrateThreshold(calibration, 0);
  ScoreSurprise(&quiet, threshold, p.formation.sim.dt);
  ScoreSurprise(&fault, threshold, p.formation.sim.dt);
  EXPECT_LE(quiet.surprise_alarms_before, 1);
  ASSERT_TRUE(fault.surprise_delay_s.has_value());
  EXPECT_LT(*fault.surprise_delay_s, 10.0);
  std::printf("max surprise rate: %.3f without the fault, %.3f after it\n", quiet.max_surprise_before, fault.max_surprise_after);
  EXPECT_GT(fault.max_surprise_after, 1.5 * quiet.max_surprise_before);
}

TEST(DetectionTest, BadSettingsAreRefused) {
  DetectionParams p = SmallLine();
  p.robot = 0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = SmallLine();
  p.build_at_s = 150;  // at the end: nothing left to watch
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(ObservedControllerTest, KeepsWhatWasHeardAndDoneAndTakesOverOnlyWhileEscaping) {
  sim::SimParams sim;
  const auto body = control::BodyLimits::From(sim);
  ObservedController c(std::make_unique<control::ClassicLogicController>(control::ClassicLogicParams{}, body), body, true);
  const sim::Action a = c.Act({.left = 2, .right = 1});
  ASSERT_EQ(c.pairs().size(), 1u);
  EXPECT_EQ(c.pairs()[0].left, 2);
  EXPECT_EQ(c.pairs()[0].intensity, 1.5);
  EXPECT_EQ(c.pairs()[0].action, a.turn > 0 ? -1 : a.turn < 0 ? 1 : 0);
  EXPECT_EQ(c.taken_over(), 0u);
}

}  // namespace
}  // namespace shoal::observer

namespace shoal::observer {
namespace {

// c0 left louder turning left, c1 the goal, c2 left louder going straight:
// a memory of turning left into the goal, never right.
learn::ClusterGraph LeftOnly() {
  learn::ClusterGraph g;
  g.situation_length = 1;
  g.peak = 1;
  g.codebook = {{1, 0.5, 0.2, -1}, {1, 1, 0.5, 0}, {1, 0.5, 0.2, 0}};
  g.nodes.resize(g.codebook.size());
  g.indices = {2, 0, 1, 2, 0, 1};
  for (int c : g.indices) g.lead_actions.push_back(static_cast<int8_t>(g.codebook[static_cast<size_t>(c)][3]));
  g.first_ticks = {0, 1, 2, 3, 4, 5};
  g.goals = {1};
  return g;
}

TEST(GraphControllerTest, AMirrorLetsAMemoryWithoutRightTurnsTurnRight) {
  sim::SimParams sim;
  const auto body = control::BodyLimits::From(sim);
  ObserverParams p;
  p.locate_similarity = 0.9;  // a left turn is not near a right one
  p.interpolate = p.extrapolate = false;
  p.mirror = false;
  GraphController without(GraphObserver(LeftOnly(), p, sim.dt), body);
  p.mirror = true;
  GraphController with(GraphObserver(LeftOnly(), p, sim.dt), body);
  EXPECT_EQ(without.observer().postulated(), 0u);
  EXPECT_GT(with.observer().postulated(), 0u);
  // The leader to the right: only the mirrored memory knows to turn right.
  const sim::SensorReading right_louder{.left = 0.1, .right = 0.2};
  const sim::Action a = without.Act(right_louder), b = with.Act(right_louder);
  EXPECT_EQ(a.turn, 0.0);
  EXPECT_EQ(without.unlocated(), 1u);
  EXPECT_LT(b.turn, 0.0);  // a right turn is a negative turn
  EXPECT_EQ(with.on_postulated(), 1u);
}

TEST(GraphObserverEdgesTest, AGapInTheMemoryIsNoEdge) {
  learn::ClusterGraph g = LeftOnly();
  g.first_ticks = {0, 1, 2, 10, 11, 12};  // ticks 3..9 dropped: 1 -> 2 was never lived
  ObserverParams p;
  p.mirror = p.interpolate = p.extrapolate = false;
  const GraphObserver o(g, p, 0.02);
  EXPECT_TRUE(o.Predict(1, 0).empty());
  EXPECT_EQ(o.Predict(2, -1).size(), 1u);
  g.first_ticks = {0, 1, 2, 3, 4, 5};
  EXPECT_EQ(GraphObserver(g, p, 0.02).Predict(1, 0).size(), 1u);
}

TEST(GraphObserverEdgesTest, LocateNextIsWhereTheNextPairWouldBeLocated) {
  ObserverParams p;
  p.mirror = p.interpolate = p.extrapolate = false;
  GraphObserver o(LeftOnly(), p, 0.02);
  memory::SensorActionPair q{.left = 1, .intensity = 0.2, .right = 0.5, .action = -1};
  const int next = o.LocateNext(q);
  EXPECT_EQ(next, 0);
  EXPECT_EQ(o.Update(q).cluster, next);
}

}  // namespace
}  // namespace shoal::observer
