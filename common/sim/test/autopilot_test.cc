#include "common/sim/autopilot.h"

#include <gtest/gtest.h>

namespace shoal::sim {
namespace {

Course Rectangle() {
  Course c;
  c.name = "rect";
  c.waypoints = {{0, 30}, {60, 30}, {60, 0}, {0, 0}};
  return c;
}

TEST(CourseAutopilotTest, TwoLapsRoundEightCornersAndEndPastTheStart) {
  SimParams p;
  p.collisions = false;
  const Course course = Rectangle();
  World w(p, {RobotState{course.waypoints[0], course.start_heading(), 0}});
  CourseAutopilot dut(course, /*loop=*/false);
  Rng rng(1);
  int steps = 0;
  while (!dut.finished() && steps < 100000) {
    const Action a = dut.Next(w.robot(0), p, rng);
    w.Step(std::span<const Action>(&a, 1));
    ++steps;
  }
  ASSERT_TRUE(dut.finished());
  EXPECT_EQ(dut.waypoints_rounded(), 8);
  EXPECT_EQ(dut.laps_done(), 2);
  // Finished heading from the upper-left corner toward the upper-right one.
  EXPECT_NEAR(w.robot(0).pos.y, 30, 1.5);
  EXPECT_GT(w.robot(0).pos.x, 3);
  EXPECT_LT(w.robot(0).pos.x, 10);
  const double expected_time = 2 * course.lap_length() / course.speed;
  EXPECT_NEAR(steps * p.dt, expected_time, 0.05 * expected_time);
}

TEST(CourseAutopilotTest, LoopNeverFinishes) {
  SimParams p;
  const Course course = Rectangle();
  World w(p, {RobotState{course.waypoints[0], course.start_heading(), 0}});
  CourseAutopilot dut(course, /*loop=*/true);
  Rng rng(1);
  for (int i = 0; i < 30000; ++i) {
    const Action a = dut.Next(w.robot(0), p, rng);
    w.Step(std::span<const Action>(&a, 1));
  }
  EXPECT_FALSE(dut.finished());
  EXPECT_GE(dut.laps_done(), 2);
}

TEST(CourseTest, RejectsTooFewWaypointsAndZeroLengthSegments) {
  Course c;
  c.waypoints = {{0, 0}};
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c.waypoints = {{0, 0}, {0, 0}};
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c.waypoints = {{0, 0}, {1, 0}};
  c.laps = 0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

TEST(CourseTest, RejectsASelfCrossingCourse) {
  Course c;
  c.name = "bow";
  c.waypoints = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};  // a bow tie: 0-1 crosses 2-3
  try {
    c.Validate();
    FAIL() << "a bow tie was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("crosses itself (segment 0-1 crosses segment 2-3)"), std::string::npos);
  }
  c.waypoints = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};  // a plain square
  EXPECT_NO_THROW(c.Validate());
  c.closed = false;
  c.waypoints = {{0, 0}, {10, 0}, {10, 10}, {5, -5}};  // open, the last leg crosses the first
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

TEST(CourseTest, AFigureEightCrossesOnPurposeOnly) {
  Course c;
  c.name = "eight";
  c.waypoints = {{45, 30}, {60, 15}, {45, 0}, {15, 30}, {0, 15}, {15, 0}};
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c.crosses_itself = true;
  EXPECT_NO_THROW(c.Validate());
}

TEST(CourseTest, SegmentSpeedsAreOnePerWaypointAndNotNegative) {
  Course c = Rectangle();
  c.segment_speed = {1, 2};
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c.segment_speed = {1, 2, -1, 0};
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  c.segment_speed = {1, 2, 0.5, 0};
  EXPECT_NO_THROW(c.Validate());
  EXPECT_EQ(c.SpeedFrom(3), c.speed);  // 0: the course's
  EXPECT_EQ(c.final_speed(), 1);       // the closed course's run-out heads for waypoint 1
  c.closed = false;
  EXPECT_EQ(c.final_speed(), 0.5);     // an open one ends on its last segment
}

TEST(CourseAutopilotTest, EachSegmentIsDrivenAtItsOwnSpeed) {
  SimParams p;
  p.collisions = false;
  Course c;
  c.name = "straight";
  c.closed = false;
  c.waypoints = {{0, 0}, {10, 0}, {20, 0}, {30, 0}};
  c.segment_speed = {0.5, 1.5, 0, 0};
  World w(p, {RobotState{c.waypoints[0], c.start_heading(), 0}});
  CourseAutopilot dut(c, /*loop=*/false);
  Rng rng(1);
  std::vector<std::pair<double, double>> seen;  // x, speed
  while (!dut.finished() && seen.size() < 100000) {
    const Action a = dut.Next(w.robot(0), p, rng);
    w.Step(std::span<const Action>(&a, 1));
    seen.push_back({w.robot(0).pos.x, a.speed});
  }
  ASSERT_TRUE(dut.finished());
  for (const auto& [x, v] : seen) {
    if (x > 1 && x < 8) {
      EXPECT_EQ(v, 0.5) << x;
    } else if (x > 11 && x < 18) {
      EXPECT_EQ(v, 1.5) << x;
    } else if (x > 21 && x < 28) {
      EXPECT_EQ(v, c.speed) << x;
    }
  }
}

TEST(RandomAutopilotTest, DeterministicAndWithinLimits) {
  SimParams p;
  RandomAutopilotParams rp;
  RandomAutopilot a(rp), b(rp);
  Rng ra(3), rb(3);
  RobotState s;
  for (int i = 0; i < 1000; ++i) {
    const Action x = a.Next(s, p, ra);
    const Action y = b.Next(s, p, rb);
    EXPECT_EQ(x.turn, y.turn);
    EXPECT_EQ(x.speed, y.speed);
    EXPECT_LE(std::abs(x.turn), p.max_turn_per_step() + 1e-15);
    EXPECT_GE(x.speed, rp.min_speed_fraction * p.top_speed);
    EXPECT_LE(x.speed, rp.max_speed_fraction * p.top_speed);
    s.heading = WrapAngle(s.heading + x.turn);
  }
}

}  // namespace
}  // namespace shoal::sim
