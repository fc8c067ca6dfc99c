#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/acoustics/render.h"
#include "common/control/classic_logic.h"
#include "common/formation/formation.h"
#include "common/sim/autopilot.h"

namespace shoal::acoustics {
namespace {

double Db(double a, double b) { return 10 * std::log10(a / b); }

// Two robots standing still: the rendered, listened-to reading is the
// analytic one, ear by ear, at 1-8 m and any bearing.
TEST(AcousticEars, StandingStillTheyReadWhatTheAnalyticModelSays) {
  sim::SimParams sp;
  for (double d : {1.0, 2.0, 4.0, 8.0}) {
    for (double bearing : {0.3, 1.2, 2.5}) {
      std::vector<sim::RobotState> s(2);
      s[0].pos = {d * std::cos(bearing), d * std::sin(bearing)};
      sim::World world(sp, s);
      AcousticEars ears({}, sp, {-1, 0});
      for (int k = 0; k < 150; ++k) ears.Listen(world);  // 3 s
      const sim::SensorReading a = world.Hear(1, 0), b = ears.Hear(world, 1, 0, nullptr);
      EXPECT_NEAR(Db(b.left, a.left), 0, 0.15) << d << " m, bearing " << bearing;
      EXPECT_NEAR(Db(b.right, a.right), 0, 0.15) << d << " m, bearing " << bearing;
    }
  }
}

TEST(AcousticEars, NoReadingBeforeAFullSecondAndTooManyRobotsAreRefused) {
  sim::SimParams sp;
  std::vector<sim::RobotState> s(2);
  s[0].pos = {2, 0};
  sim::World world(sp, s);
  AcousticEars ears({}, sp, {-1, 0});
  ears.Listen(world);
  const sim::SensorReading r = ears.Hear(world, 1, 0, nullptr);
  EXPECT_EQ(r.left, 0);
  EXPECT_EQ(ears.not_ready(), 1u);
  // Table 4.3 holds four bands: a fifth robot does not fit.
  EXPECT_THROW(AcousticEars({}, sp, {-1, 0, 1, 2, 3}), std::invalid_argument);
}

struct Straight final : sim::LeaderPilot {
  sim::Action Next(const sim::RobotState&, const sim::SimParams& p, Rng&) override { return {0, 0.5 * p.top_speed}; }
};

struct LineRun {
  formation::FormationResult result;
  double mean_y = 0;     // the first follower's mean lateral offset after settling
};

LineRun RunLine(bool acoustic, std::optional<Wall> wall, bool straight, bool fast = false) {
  formation::FormationParams fp;
  fp.robots = 4;
  fp.duration = straight ? 40 : 200;
  fp.settle_time = 15;
  fp.start_heading_jitter = 0;
  fp.sim.collisions = true;
  if (acoustic) {
    RenderParams rp;
    rp.harmonic_level = 0.3;
    rp.noise = 1e-4;
    rp.wall = wall;
    rp.sample_rate = 11025;
    if (fast) {
      // Chirps 100 ms every 250 ms, listened to 8 times a second over 250 ms.
      rp.chirp.duration = 0.1;
      rp.chirp.period = 0.25;
      rp.chirp.ramp = 0.01;
      rp.listener.update_hz = 8;
      rp.listener.average_s = 0.25;
    }
    fp.ears = AcousticEarsFactory(rp, fp.sim);
  }
  // The two-lap rectangle of §5.6, one lap.
  sim::Course course;
  course.waypoints = {{0, 30}, {60, 30}, {60, 0}, {0, 0}};
  course.laps = 1;
  sim::CourseAutopilot rectangle(course, false);
  Straight line;
  sim::LeaderPilot& pilot = straight ? static_cast<sim::LeaderPilot&>(line) : rectangle;
  const double heading = straight ? 0.0 : course.start_heading();
  const sim::Vec2 start = straight ? sim::Vec2{0, 0} : course.waypoints[0];
  const auto body = control::BodyLimits::From(fp.sim);
  control::ClassicLogicParams cl;
  double y = 0;
  int ny = 0;
  LineRun out;
  out.result = formation::RunFormation(
      fp, pilot, heading, start, [&](int) { return std::make_unique<control::ClassicLogicController>(cl, body); },
      [&](const sim::World& w) {
        if (w.time() > fp.settle_time) {
          y += w.robot(1).pos.y;
          ++ny;
        }
      });
  out.mean_y = ny ? y / ny : 0;
  return out;
}

// The same line of four on the rectangle, analytic and rendered: both hold
// it when the listener keeps up — chirps 100 ms every 250 ms, 8 updates a
// second over 250 ms. With the seed's listener (400 ms a second, 4 updates a
// second over one second) classic logic, which turns every 20 ms on what it
// hears, acts on readings up to a second old and loses its leader; the line
// below prints that run's figures beside the others.
TEST(AcousticEars, ALineHoldsInBothModes) {
  const LineRun analytic = RunLine(false, std::nullopt, false);
  const LineRun fast = RunLine(true, std::nullopt, false, true);
  const LineRun seed_listener = RunLine(true, std::nullopt, false);
  std::printf("analytic %.2f m, %d lost; rendered, fast chirps %.2f m, %d lost; rendered, the seed's listener %.2f m, %d lost\n",
              analytic.result.mean_distance, analytic.result.lost_leader_events, fast.result.mean_distance,
              fast.result.lost_leader_events, seed_listener.result.mean_distance, seed_listener.result.lost_leader_events);
  EXPECT_EQ(analytic.result.lost_leader_events, 0);
  EXPECT_EQ(fast.result.lost_leader_events, 0);
  EXPECT_GT(analytic.result.mean_distance, 0.5);
  EXPECT_LT(std::abs(fast.result.mean_distance - analytic.result.mean_distance), 0.3)
      << "analytic " << analytic.result.mean_distance << " m, rendered " << fast.result.mean_distance << " m";
}

// Fig 4.5: with a wall beside the course, its echo makes the near ear
// louder and the follower drifts toward the wall.
TEST(AcousticEars, AWallDrawsTheFollowerTowardIt) {
  const LineRun open = RunLine(true, std::nullopt, true);
  Wall w;
  w.point = {0, 1.0};
  w.normal = {0, -1};
  w.reflection = 0.8;
  const LineRun walled = RunLine(true, w, true);
  std::printf("lateral offset of the first follower: %.3f m in the open, %.3f m beside the wall\n", open.mean_y, walled.mean_y);
  EXPECT_GT(walled.mean_y, open.mean_y + 0.2) << "open " << open.mean_y << " m, walled " << walled.mean_y << " m";
}

}  // namespace
}  // namespace shoal::acoustics
