#include "common/formation/formation.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/control/classic_logic.h"

namespace shoal::formation {
namespace {

TEST(AssignmentTest, LineFollowsThePrevious) {
  const Assignment a = Assignment::Line(4);
  EXPECT_EQ(a.leader_of, (std::vector<int>{-1, 0, 1, 2}));
}

// The push grows with how lopsided a close sibling sounds and vanishes for
// one straight ahead or behind (a tie must not send the robot off).
TEST(RepelTurnTest, AwayFromTheLouderSideAndNothingOnATie) {
  const TreeRepulsion repel;  // gain 1.6, bearing gain 1.5
  const double level = 0.1, max_turn = 0.06;
  const sim::SensorReading on_left{2.0, 1.0}, on_right{1.0, 2.0}, in_line{1.5, 1.5}, far_left{0.09, 0.01};
  EXPECT_LT(RepelTurn(std::span(&on_left, 1), level, repel, max_turn), 0.0);   // turns right
  EXPECT_GT(RepelTurn(std::span(&on_right, 1), level, repel, max_turn), 0.0);  // turns left
  EXPECT_EQ(RepelTurn(std::span(&in_line, 1), level, repel, max_turn), 0.0);
  EXPECT_EQ(RepelTurn(std::span(&far_left, 1), level, repel, max_turn), 0.0);  // quieter than `level`
  // (2 - 1) / 3 x 1.5 = 0.5 of a full push at full strength (heard 1.5 >= 2 x level).
  EXPECT_DOUBLE_EQ(RepelTurn(std::span(&on_left, 1), level, repel, max_turn), -0.5 * 1.6 * max_turn);
  const sim::SensorReading both[2] = {on_left, on_right};
  EXPECT_DOUBLE_EQ(RepelTurn(both, level, repel, max_turn), 0.0);  // pushes cancel
  TreeRepulsion off = repel;
  off.gain = 0;
  EXPECT_EQ(RepelTurn(std::span(&on_left, 1), level, off, max_turn), 0.0);
  TreeRepulsion bad = repel;
  bad.bearing_gain = 0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(YieldSpeedTest, SlowsForACloseSiblingDeadAheadOrBehindOnly) {
  TreeRepulsion repel;
  repel.yield_distance = 1.4;  // yield_tie 0.3
  sim::SimParams sim;          // ambient volume 1
  const double level = YieldLevel(sim, repel);
  EXPECT_DOUBLE_EQ(level, 1.0 / (1.4 * 1.4));
  const sim::SensorReading ahead{1.5 * level, 1.5 * level}, beside{2.0 * level, 0.5 * level},
      far{0.9 * level, 0.9 * level}, touching{3.0 * level, 3.0 * level};
  EXPECT_DOUBLE_EQ(YieldSpeed(std::span(&ahead, 1), level, repel), 0.5);  // half again as loud: half speed
  EXPECT_EQ(YieldSpeed(std::span(&beside, 1), level, repel), 1.0);        // lopsided: the turn pushes it away
  EXPECT_EQ(YieldSpeed(std::span(&far, 1), level, repel), 1.0);
  EXPECT_EQ(YieldSpeed(std::span(&touching, 1), level, repel), 0.0);
  const sim::SensorReading two[2] = {far, ahead};
  EXPECT_DOUBLE_EQ(YieldSpeed(two, level, repel), 0.5);  // the closest tie counts
  TreeRepulsion off;
  EXPECT_EQ(YieldLevel(sim, off), 0.0);
  EXPECT_EQ(YieldSpeed(std::span(&touching, 1), YieldLevel(sim, off), off), 1.0);
  repel.yield_tie = 0;
  EXPECT_THROW(repel.Validate(), std::invalid_argument);
}

TEST(AssignmentTest, TreeFollowsHalfAndEverySiblingRepels) {
  const Assignment a = Assignment::Tree(8);
  EXPECT_EQ(a.leader_of, (std::vector<int>{-1, 0, 1, 1, 2, 2, 3, 3}));
  // Level {4..7}: 5 and 6 are in different sub-trees but on one level (the dissertation missed this pair).
  EXPECT_NE(std::find(a.repel[5].begin(), a.repel[5].end(), 6), a.repel[5].end());
  EXPECT_NE(std::find(a.repel[6].begin(), a.repel[6].end(), 5), a.repel[6].end());
  EXPECT_EQ(a.repel[4].size(), 3u);
  EXPECT_EQ(a.repel[2], (std::vector<int>{3}));
  EXPECT_TRUE(a.repel[1].empty());
}

FormationResult RunClassic(const FormationParams& p) {
  sim::Course c;
  c.waypoints = {{0, 30}, {60, 30}, {60, 0}, {0, 0}};
  sim::CourseAutopilot pilot(c, true);
  const auto body = control::BodyLimits::From(p.sim);
  control::ClassicLogicParams cl;
  cl.stop_intensity = 0.8;
  return RunFormation(p, pilot, c.start_heading(), c.waypoints[0],
                      [&](int) { return std::make_unique<control::ClassicLogicController>(cl, body); });
}

TEST(FormationTest, AlignedClassicLineHoldsAndIsDeterministic) {
  FormationParams p;
  p.robots = 5;
  p.duration = 300;
  p.start_heading_jitter = 0;
  const FormationResult a = RunClassic(p);
  const FormationResult b = RunClassic(p);
  EXPECT_EQ(a.lost_leader_events, 0);
  EXPECT_LT(a.max_distance, 10.0);
  ASSERT_EQ(a.trajectory.size(), 5u);
  EXPECT_EQ(a.trajectory[4].back().x, b.trajectory[4].back().x);
  EXPECT_EQ(a.mean_distance, b.mean_distance);
  EXPECT_EQ(a.time.size(), a.distance[0].size());
}

TEST(FormationTest, AFollowerThatCannotHearIsLost) {
  FormationParams p;
  p.robots = 3;
  p.duration = 60;
  p.settle_time = 0;
  sim::RandomAutopilot pilot(sim::RandomAutopilotParams{});
  struct Deaf final : control::Controller {
    sim::Action Act(const sim::SensorReading&) override { return {0, 0}; }
    std::string name() const override { return "deaf"; }
  };
  const FormationResult r =
      RunFormation(p, pilot, 0, {0, 0}, [](int) { return std::make_unique<Deaf>(); });
  EXPECT_GE(r.lost_leader_events, 1);
  EXPECT_EQ(r.followers_ever_lost, 1);  // only robot 1 (robot 2's leader, 1, stays put)
}

// Contacts after settling are the run's contacts less those of its first
// settle_time: followers that drive flat out ahead ram a leader standing
// still, at once and again as they bounce back into it.
TEST(FormationTest, ContactsAfterSettlingLeaveOutTheFirstSeconds) {
  struct Rammer final : control::Controller {
    sim::Action Act(const sim::SensorReading&) override { return {0, 1}; }
    std::string name() const override { return "rammer"; }
  };
  FormationParams p;
  p.robots = 4;
  p.duration = 60;
  p.start_heading_jitter = 0;
  p.sim.collisions = true;
  const auto run = [&](double settle) {
    p.settle_time = settle;
    struct Parked final : sim::LeaderPilot {
      sim::Action Next(const sim::RobotState&, const sim::SimParams&, Rng&) override { return {0, 0}; }
    } pilot;
    return RunFormation(p, pilot, 0, {0, 0}, [](int) { return std::make_unique<Rammer>(); });
  };
  const FormationResult all = run(0), late = run(30);
  ASSERT_GT(all.collisions, 0u);
  EXPECT_EQ(all.collisions_settled, all.collisions);
  EXPECT_EQ(late.collisions, all.collisions);  // the same run; only the statistics differ
  EXPECT_LT(late.collisions_settled, late.collisions);
}

// A noisier world from 60 s on: the same poses as a quiet run until then,
// others after, and the same again for the same seed.
TEST(FormationTest, ANoiseEventChangesTheWorldFromItsTickOn) {
  FormationParams p;
  p.robots = 4;
  p.duration = 120;
  p.start_heading_jitter = 0;
  const FormationResult quiet = RunClassic(p);
  WorldEvent louder;
  louder.at_s = 60;
  louder.sensor_noise = 0.2;
  p.events.push_back(louder);
  p.Validate();
  const FormationResult noisy = RunClassic(p), again = RunClassic(p);
  const size_t at = static_cast<size_t>(59 / p.sample_period);  // a sample a second before the event
  ASSERT_GT(noisy.trajectory[3].size(), at + 10);
  EXPECT_EQ(noisy.trajectory[3][at].x, quiet.trajectory[3][at].x);
  EXPECT_NE(noisy.trajectory[3].back().x, quiet.trajectory[3].back().x);
  EXPECT_EQ(noisy.trajectory[3].back().x, again.trajectory[3].back().x);
  p.events.back().sensor_noise = 1.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

// Noisy ears reach the sibling readings too (they used to abort a noisy tree),
// and the run stays a function of the seed.
TEST(FormationTest, NoisyTreeRunsAndIsDeterministic) {
  FormationParams p;
  p.kind = Kind::kTree;
  p.robots = 7;
  p.duration = 60;
  p.start_heading_jitter = 0;
  p.sim.sensor_noise = 0.05;
  const FormationResult a = RunClassic(p);
  const FormationResult b = RunClassic(p);
  EXPECT_EQ(a.mean_distance, b.mean_distance);
  EXPECT_EQ(a.trajectory[6].back().x, b.trajectory[6].back().x);
  p.seed = 2;
  EXPECT_NE(RunClassic(p).mean_distance, a.mean_distance);
}

TEST(FormationTest, RejectsBadParameters) {
  FormationParams p;
  p.robots = 1;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p.robots = 3;
  p.duration = -1;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

// A leader that doubles back past its follower and goes on behind it: the
// loss is traced to the last tick it was near, behind the follower's ears,
// after half a turn; the base rate counts the ticks near and behind.
TEST(FormationObserverTest, TracesALossBackToWhereTheLeaderWasWhenLastNear) {
  FormationParams p;
  p.robots = 2;
  p.settle_time = 0;
  p.duration = 10;
  const double dt = p.sim.dt;
  sim::World world(p.sim, {sim::RobotState{}, sim::RobotState{}});
  FormationObserver observer(p, Assignment::Line(2));
  const auto place = [&](sim::Vec2 leader, double heading) {
    sim::RobotState l;
    l.pos = leader;
    l.heading = heading;
    world.set_robot(0, l);
    world.set_robot(1, sim::RobotState{});  // the follower at the origin, facing +x
  };
  uint64_t k = 0;
  for (; k < 50; ++k) place({2, 0}, 0), observer.Observe(world, k);           // ahead, near
  for (; k < 100; ++k) place({-2.5, 0}, M_PI), observer.Observe(world, k);    // doubled back: behind, near
  for (; k < 110; ++k) place({-20, 0}, M_PI), observer.Observe(world, k);     // gone on behind: lost
  const FormationResult r = observer.Finish(world, false);
  ASSERT_EQ(r.losses.size(), 1u);
  const LossEvent& e = r.losses[0];
  EXPECT_EQ(e.follower, 1);
  EXPECT_EQ(e.leader, 0);
  EXPECT_NEAR(e.near_at_s, 91 * dt, 1e-9);  // the last sample period near: tick 90
  EXPECT_NEAR(e.lost_at_s, 101 * dt, 1e-9);
  EXPECT_TRUE(e.behind);
  EXPECT_NEAR(std::abs(e.bearing_deg), 180, 1e-9);
  EXPECT_NEAR(e.leader_turned_deg, 180, 1e-9);
  EXPECT_NEAR(e.closest_m, 2, 1e-9);
  EXPECT_EQ(r.near_samples, 10u);  // once a sample period (0.2 s)
  EXPECT_EQ(r.near_samples_behind, 5u);
  EXPECT_EQ(r.lost_leader_events, 1);
}

// The leader's turning counts only in the 5 s before the follower leaves;
// a follower never near is lost with nothing to trace it to.
TEST(FormationObserverTest, CountsTheLeadersTurningInTheWindowAndMarksALossNeverNear) {
  FormationParams p;
  p.robots = 3;  // a line: robot 2 follows robot 1, which follows the leader
  p.settle_time = 0;
  p.duration = 20;
  sim::World world(p.sim, {sim::RobotState{}, sim::RobotState{}, sim::RobotState{}});
  FormationObserver observer(p, Assignment::Line(3));
  const auto place = [&](sim::Vec2 leader, double heading) {
    sim::RobotState l, far;
    l.pos = leader;
    l.heading = heading;
    far.pos = {50, 50};  // robot 2, never within 10 m of robot 1
    world.set_robot(0, l);
    world.set_robot(1, sim::RobotState{});
    world.set_robot(2, far);
  };
  uint64_t k = 0;
  for (; k < 100; ++k) place({2, 0}, 0), observer.Observe(world, k);
  for (; k < 600; ++k) place({2, 0}, M_PI), observer.Observe(world, k);  // half a turn, 10 s before it goes
  for (; k < 700; ++k) place({2, 0}, 0), observer.Observe(world, k);     // and back, within the 5 s
  place({20, 0}, 0), observer.Observe(world, k);                         // from near to lost in a tick
  const FormationResult r = observer.Finish(world, false);
  ASSERT_EQ(r.losses.size(), 2u);
  EXPECT_EQ(r.losses[0].follower, 2);  // at the first tick
  EXPECT_LT(r.losses[0].near_at_s, 0);
  EXPECT_EQ(r.losses[1].follower, 1);
  EXPECT_NEAR(r.losses[1].near_at_s, 691 * p.sim.dt, 1e-9);
  EXPECT_FALSE(r.losses[1].behind);
  EXPECT_NEAR(r.losses[1].bearing_deg, 0, 1e-9);
  EXPECT_NEAR(r.losses[1].leader_turned_deg, 180, 1e-9);
}

}  // namespace
}  // namespace shoal::formation
