#include "common/sim/world.h"

#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <set>

namespace shoal::sim {
namespace {

SimParams NoCollisions() {
  SimParams p;
  p.collisions = false;
  return p;
}

TEST(WorldTest, KinematicsClampSpeedAndTurn) {
  World dut(NoCollisions(), {RobotState{{0, 0}, 0, 0}});
  const Action fast{10.0, 5.0};
  dut.Step(std::span<const Action>(&fast, 1));
  EXPECT_DOUBLE_EQ(dut.robot(0).speed, 1.8);
  EXPECT_NEAR(dut.robot(0).heading, M_PI * 0.02, 1e-12);
  EXPECT_NEAR(Norm(dut.robot(0).pos), 1.8 * 0.02, 1e-12);
  EXPECT_NEAR(dut.time(), 0.02, 1e-15);
}

TEST(WorldTest, TurnsInPlace) {
  World dut(NoCollisions(), {RobotState{{1, 2}, 0, 0}});
  const Action spin{0.05, 0.0};
  for (int i = 0; i < 10; ++i) dut.Step(std::span<const Action>(&spin, 1));
  EXPECT_NEAR(dut.robot(0).heading, 0.5, 1e-12);
  EXPECT_EQ(dut.robot(0).pos.x, 1);
  EXPECT_EQ(dut.robot(0).pos.y, 2);
}

TEST(WorldTest, EarsAt45DegreesEitherSideOfTheFront) {
  World dut(NoCollisions(), {RobotState{{0, 0}, M_PI / 2, 0}});  // facing +y
  const Vec2 l = dut.LeftEar(0), r = dut.RightEar(0);
  const double k = 0.5 * std::sqrt(0.5);
  EXPECT_NEAR(l.x, -k, 1e-12);
  EXPECT_NEAR(l.y, k, 1e-12);
  EXPECT_NEAR(r.x, k, 1e-12);
  EXPECT_NEAR(r.y, k, 1e-12);
}

TEST(WorldTest, InverseSquareAndLouderEarTowardTheSource) {
  World dut(NoCollisions(), {RobotState{{0, 0}, 0, 0}, RobotState{{0, 5}, 0, 0}, RobotState{{0, 10}, 0, 0}});
  // Robot 1 is to robot 0's left (heading +x, +y is left).
  const SensorReading near = dut.Hear(0, 1);
  EXPECT_GT(near.left, near.right);
  const Vec2 le = dut.LeftEar(0);
  EXPECT_NEAR(near.left, 1.0 / Dot(le - Vec2{0, 5}, le - Vec2{0, 5}), 1e-12);
  const SensorReading far = dut.Hear(0, 2);
  EXPECT_NEAR(far.left / near.left, Dot(le - Vec2{0, 5}, le - Vec2{0, 5}) / Dot(le - Vec2{0, 10}, le - Vec2{0, 10}), 1e-12);
}

TEST(WorldTest, FasterSourceIsLouderAndGainsScaleEars) {
  SimParams p = NoCollisions();
  p.left_gain = 2.0;
  World dut(p, {RobotState{{0, 0}, 0, 0}, RobotState{{3, 0}, 0, 0}});
  const SensorReading still = dut.Hear(0, 1);
  EXPECT_NEAR(still.left, 2.0 * still.right, 1e-12) << "source dead ahead, left ear has twice the gain";
  dut.set_robot(1, RobotState{{3, 0}, 0, 1.0});
  const SensorReading moving = dut.Hear(0, 1);
  EXPECT_NEAR(moving.right / still.right, (1.0 + 0.5) / 1.0, 1e-12);
}

TEST(WorldTest, HeadOnCollisionBouncesAndSeparates) {
  SimParams p;
  World dut(p, {RobotState{{0, 0}, 0, 1.0}, RobotState{{1.2, 0}, M_PI, 1.0}});
  std::vector<Action> a = {{0, 1.0}, {0, 1.0}};
  int steps = 0;
  while (dut.collisions() == 0 && steps++ < 100) dut.Step(a);
  ASSERT_EQ(dut.collisions(), 1u);
  EXPECT_GE(Distance(dut.robot(0).pos, dut.robot(1).pos), 1.0 - 1e-9);
  // Equal masses head-on: velocities exchanged, so each now heads back.
  EXPECT_NEAR(std::abs(dut.robot(0).heading), M_PI, 1e-9);
  EXPECT_NEAR(dut.robot(1).heading, 0.0, 1e-9);
}

// Contacts are resolved in the order they are listed, so the order is part
// of the result: by i, then by the cell of j around i's (dx, then dy, each
// -1..1, cells one collision radius wide), then by j. Checked against a brute
// force over a fresh world (shuffled positions) and over rounds of small
// moves (the kept order mended from step to step).
TEST(WorldTest, ContactsAreTheBruteForcePairsInResolutionOrder) {
  Rng rng(4);
  const int n = 2000;
  std::vector<RobotState> robots(n);
  for (auto& r : robots) r.pos = {rng.Uniform(-40, 40), rng.Uniform(-40, 40)};
  robots[7].pos = {3.0, -2.0};  // on cell corners
  robots[8].pos = {3.5, -2.0};
  SimParams p;
  World dut(p, robots);
  const std::vector<Action> still(robots.size());
  for (int round = 0; round < 5; ++round) {
    if (round > 0)
      for (int i = 0; i < n; ++i) {
        RobotState r = dut.robot(i);
        r.pos = {r.pos.x + rng.Uniform(-0.3, 0.3), r.pos.y + rng.Uniform(-0.3, 0.3)};
        dut.set_robot(i, r);
      }
    std::vector<Vec2> at(n);
    for (int i = 0; i < n; ++i) at[i] = dut.robot(i).pos;
    dut.Step(still);  // speed 0: the contacts are found where the robots were placed
    const auto cell = [&](double v) { return static_cast<int64_t>(std::floor(v / p.collision_radius)); };
    std::vector<std::pair<int, int>> expected;
    for (int i = 0; i < n; ++i)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int j = i + 1; j < n; ++j) {
            if (cell(at[j].x) != cell(at[i].x) + dx || cell(at[j].y) != cell(at[i].y) + dy) continue;
            const Vec2 d = at[j] - at[i];
            if (Dot(d, d) < p.collision_radius * p.collision_radius) expected.emplace_back(i, j);
          }
    EXPECT_EQ(dut.last_contacts(), expected) << "round " << round;
    EXPECT_GT(expected.size(), 100u);
  }
}

TEST(WorldTest, RejectsSensorOffsetOutOfRange) {
  SimParams p;
  p.sensor_offset = 7;
  EXPECT_THROW(World(p, {}), std::invalid_argument);
  p.sensor_offset = 0.1;
  EXPECT_THROW(World(p, {}), std::invalid_argument);
}

TEST(WorldTest, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(0.1 - 4 * M_PI), 0.1, 1e-12);
}

}  // namespace
}  // namespace shoal::sim
