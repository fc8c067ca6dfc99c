#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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

// The first tick already has a reading (the robots were heard standing at
// their start first); only a Hear before any Listen gets zeros, counted.
TEST(AcousticEars, TheFirstTickHasAReadingAndTooManyRobotsAreRefused) {
  sim::SimParams sp;
  std::vector<sim::RobotState> s(2);
  s[0].pos = {2, 0};
  sim::World world(sp, s);
  AcousticEars ears({}, sp, {-1, 0});
  EXPECT_EQ(ears.Hear(world, 1, 0, nullptr).left, 0);
  EXPECT_EQ(ears.not_ready(), 1u);
  ears.Listen(world);
  const sim::SensorReading r = ears.Hear(world, 1, 0, nullptr), a = world.Hear(1, 0);
  EXPECT_NEAR(Db(r.left, a.left), 0, 0.15);
  EXPECT_EQ(ears.not_ready(), 1u);
  // Table 4.3 holds four bands: a fifth robot does not fit.
  EXPECT_THROW(AcousticEars({}, sp, {-1, 0, 1, 2, 3}), std::invalid_argument);
}

struct Straight final : sim::LeaderPilot {
  sim::Action Next(const sim::RobotState&, const sim::SimParams& p, Rng&) override { return {0, 0.5 * p.top_speed}; }
};

struct LineRun {
  formation::FormationResult result;
  double max_y = 0;      // the farthest it went to the leader's left (toward the wall)
  std::vector<double> db;  // |rendered - analytic| reading of the first follower's left ear, each tick after settling
};

// Classic logic for the dissertation's listener, whose readings are up to a second
// old: a narrow on-center zone (at range 20 % of difference is a leader well
// off to the side) and a slow turn (a fast one overshoots before the reading
// catches up).
control::ClassicLogicParams ForSlowReadings() {
  control::ClassicLogicParams cl;
  cl.on_center = 0.1;
  cl.turn_fraction = 0.3;
  cl.cruise_fraction = 0.75;
  return cl;
}

LineRun RunLine(bool acoustic, std::optional<Wall> wall, bool straight, bool fast = false,
                const control::ClassicLogicParams& cl = {}) {
  AcousticEars* ears = nullptr;
  LineRun out;
  formation::FormationParams fp;
  // The wall runs: one follower behind a leader driving straight beside it.
  fp.robots = straight ? 2 : 4;
  fp.duration = straight ? 12 : 200;
  fp.settle_time = straight ? 2 : 15;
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
    fp.ears = [rp, sim = fp.sim, &ears](const std::vector<int>& leader_of) {
      auto e = std::make_unique<AcousticEars>(rp, sim, leader_of);
      ears = e.get();
      return e;
    };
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
  out.result = formation::RunFormation(
      fp, pilot, heading, start, [&](int) { return std::make_unique<control::ClassicLogicController>(cl, body); },
      [&](const sim::World& w) {
        if (std::getenv("SHOAL_TRACE_Y") && w.tick() % 50 == 0)
          std::printf("t %.0f y1 %.2f x1 %.2f x0 %.2f\n", w.time(), w.robot(1).pos.y, w.robot(1).pos.x, w.robot(0).pos.x);
        out.max_y = std::max(out.max_y, w.robot(1).pos.y);
        if (w.time() > fp.settle_time) {
          if (ears) out.db.push_back(std::abs(Db(ears->Hear(w, 1, 0, nullptr).left, w.Hear(1, 0).left)));
        }
      });
  return out;
}

// The same line of four on the rectangle, analytic and rendered: both hold
// it when the listener keeps up — chirps 100 ms every 250 ms, 8 updates a
// second over 250 ms. With the dissertation's listener (400 ms a second, 4 updates a
// second over one second) classic logic at full turn acts on readings up to
// a second old and loses its leader (printed beside the others); tuned for
// slow readings it holds in both modes (next test).
TEST(AcousticEars, ALineHoldsInBothModes) {
  const LineRun analytic = RunLine(false, std::nullopt, false);
  const LineRun fast = RunLine(true, std::nullopt, false, true);
  const LineRun dissertation_listener = RunLine(true, std::nullopt, false);
  std::printf("analytic %.2f m, %d lost; rendered, fast chirps %.2f m, %d lost; rendered, the dissertation's listener %.2f m, %d lost\n",
              analytic.result.mean_distance, analytic.result.lost_leader_events, fast.result.mean_distance,
              fast.result.lost_leader_events, dissertation_listener.result.mean_distance,
              dissertation_listener.result.lost_leader_events);
  std::vector<double> db = fast.db;
  std::sort(db.begin(), db.end());
  const double median = db[db.size() / 2], p90 = db[db.size() * 9 / 10];
  std::printf("rendered vs analytic reading while following (fast chirps): median %.2f dB, 90th percentile %.2f dB\n",
              median, p90);
  EXPECT_LT(median, 1.5);  // the listener averages the last 250 ms: the reading lags a moving leader
  EXPECT_LT(p90, 3.0);
  EXPECT_EQ(analytic.result.lost_leader_events, 0);
  EXPECT_EQ(fast.result.lost_leader_events, 0);
  EXPECT_GT(analytic.result.mean_distance, 0.5);
  EXPECT_LT(std::abs(fast.result.mean_distance - analytic.result.mean_distance), 0.3)
      << "analytic " << analytic.result.mean_distance << " m, rendered " << fast.result.mean_distance << " m";
}

TEST(AcousticEars, ALineHoldsOnTheDissertationsListenerWithClassicLogicForSlowReadings) {
  const LineRun analytic = RunLine(false, std::nullopt, false, false, ForSlowReadings());
  const LineRun rendered = RunLine(true, std::nullopt, false, false, ForSlowReadings());
  std::vector<double> db = rendered.db;
  std::sort(db.begin(), db.end());
  const double median = db[db.size() / 2], p90 = db[db.size() * 9 / 10];
  std::printf("the dissertation's listener, classic logic for slow readings: analytic %.2f m (max %.2f), %d lost; rendered %.2f m "
              "(max %.2f), %d lost; rendered vs analytic reading: median %.2f dB, 90th percentile %.2f dB\n",
              analytic.result.mean_distance, analytic.result.max_distance, analytic.result.lost_leader_events,
              rendered.result.mean_distance, rendered.result.max_distance, rendered.result.lost_leader_events, median, p90);
  EXPECT_EQ(analytic.result.lost_leader_events, 0);
  EXPECT_EQ(rendered.result.lost_leader_events, 0);
  EXPECT_LT(rendered.result.max_distance, 8.0);
  EXPECT_LT(median, 3.0);  // a one-second average of a leader that moved up to 1.2 m in it
}

// Fig 4.5: with a wall beside the course (1 m to the leader's left), its
// echo makes the near ear louder and the follower drifts toward the wall.
TEST(AcousticEars, AWallDrawsTheFollowerTowardIt) {
  const LineRun open = RunLine(true, std::nullopt, true);
  Wall w;
  w.point = {0, 1.0};
  w.normal = {0, -1};
  w.reflection = 0.8;
  const LineRun walled = RunLine(true, w, true);
  std::printf("the follower's farthest move toward the wall side: %.3f m in the open, %.3f m beside the wall\n", open.max_y,
              walled.max_y);
  EXPECT_LT(open.max_y, 0.05);
  EXPECT_GT(walled.max_y, 0.3) << "open " << open.max_y << " m, walled " << walled.max_y << " m";
}

}  // namespace
}  // namespace shoal::acoustics
