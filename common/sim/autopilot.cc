#include "common/sim/autopilot.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace shoal::sim {

void RandomAutopilotParams::Validate() const {
  SHOAL_THROW_UNLESS(min_speed_fraction >= 0 && min_speed_fraction <= max_speed_fraction && max_speed_fraction <= 1,
                     "min_speed_fraction/max_speed_fraction: expected 0 <= min <= max <= 1");
  SHOAL_THROW_UNLESS(min_hold > 0 && min_hold <= max_hold, "min_hold_s/max_hold_s: expected 0 < min <= max");
  SHOAL_THROW_UNLESS(max_heading_change >= 0 && max_heading_change <= M_PI,
                     "max_heading_change_deg: expected 0..180");
}

void Course::Validate() const {
  SHOAL_THROW_UNLESS(waypoints.size() >= 2,
                     "waypoint: course '" + name + "' has " + std::to_string(waypoints.size()) + " waypoint(s), expected at least 2");
  const size_t n = waypoints.size();
  for (size_t i = 0; i < n; ++i)
    SHOAL_THROW_UNLESS(std::isfinite(waypoints[i].x) && std::isfinite(waypoints[i].y),
                       "waypoint " + std::to_string(i) + " of course '" + name + "' is not finite");
  const size_t segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const Vec2 a = waypoints[i], b = waypoints[(i + 1) % n];
    SHOAL_THROW_UNLESS(std::isfinite(a.x) && std::isfinite(a.y), "waypoint " + std::to_string(i) + " of course '" + name + "' is not finite");
    SHOAL_THROW_UNLESS(Distance(a, b) > 1e-9, "waypoint " + std::to_string(i) + " of course '" + name + "' starts a zero-length segment");
  }
  // A course that crosses itself has no inside and outside: the turns the
  // evaluation counts and the side a follower falls to stop meaning anything.
  auto cross = [](Vec2 o, Vec2 a, Vec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); };
  for (size_t i = 0; i < segments && !crosses_itself; ++i) {
    for (size_t j = i + 1; j < segments; ++j) {
      const bool adjacent = j == i + 1 || (closed && i == 0 && j == segments - 1);
      if (adjacent) continue;
      const Vec2 a = waypoints[i], b = waypoints[(i + 1) % n], c = waypoints[j], d = waypoints[(j + 1) % n];
      const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
      SHOAL_THROW_UNLESS(!(((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0),
                         "waypoint: course '" + name + "' crosses itself (segment " + std::to_string(i) + "-" +
                             std::to_string((i + 1) % n) + " crosses segment " + std::to_string(j) + "-" +
                             std::to_string((j + 1) % n) + "); a figure-eight says crosses_itself: true");
    }
  }
  SHOAL_THROW_UNLESS(laps >= 1, "laps = " + std::to_string(laps) + ": expected >= 1");
  SHOAL_THROW_UNLESS(speed > 0, "speed_mps: expected > 0");
  SHOAL_THROW_UNLESS(segment_speed.empty() || segment_speed.size() == n,
                     "waypoint speed_mps: course '" + name + "' has " + std::to_string(segment_speed.size()) +
                         " segment speeds for " + std::to_string(n) + " waypoints, expected one per waypoint");
  for (size_t i = 0; i < segment_speed.size(); ++i)
    SHOAL_THROW_UNLESS(std::isfinite(segment_speed[i]) && segment_speed[i] >= 0,
                       "waypoint " + std::to_string(i) + " speed_mps = " + std::to_string(segment_speed[i]) + " of course '" +
                           name + "': expected >= 0 (0: the course's)");
  SHOAL_THROW_UNLESS(arrive_radius > 0, "arrive_radius_m: expected > 0");
  SHOAL_THROW_UNLESS(run_out >= 0, "run_out_m: expected >= 0");
}

double Course::start_heading() const {
  const Vec2 d = waypoints[1] - waypoints[0];
  return std::atan2(d.y, d.x);
}

double Course::lap_length() const {
  double len = 0;
  const size_t n = waypoints.size();
  for (size_t i = 0; i + 1 < n; ++i) len += Distance(waypoints[i], waypoints[i + 1]);
  if (closed) len += Distance(waypoints[n - 1], waypoints[0]);
  return len;
}

RandomAutopilot::RandomAutopilot(const RandomAutopilotParams& p) : p_(p) { p_.Validate(); }

RandomAutopilot::Leg RandomAutopilot::DrawLeg(const RandomAutopilotParams& p, double heading, const SimParams& sim,
                                              Rng& rng) {
  Leg leg;
  leg.speed = sim.top_speed * rng.Uniform(p.min_speed_fraction, p.max_speed_fraction);
  leg.heading = WrapAngle(heading + rng.Uniform(-p.max_heading_change, p.max_heading_change));
  leg.steps = std::max(1, static_cast<int>(std::lround(rng.Uniform(p.min_hold, p.max_hold) / sim.dt)));
  return leg;
}

CourseAutopilot::CourseAutopilot(const Course& course, bool loop) : course_(course), loop_(loop) {
  course_.Validate();
}

int CourseAutopilot::laps_done() const {
  return rounded_ / static_cast<int>(course_.waypoints.size());
}

Action CourseAutopilot::Next(const RobotState& self, const SimParams& sim, Rng& /*rng*/) {
  if (finished_) return {0.0, 0.0};
  const size_t n = course_.waypoints.size();
  if (running_out_) {
    if (Distance(self.pos, run_out_from_) >= course_.run_out) {
      finished_ = true;
      return {0.0, 0.0};
    }
  } else if (Distance(self.pos, course_.waypoints[target_]) <= course_.arrive_radius) {
    ++rounded_;
    const bool at_end = !course_.closed && target_ + 1 == n;
    if (!loop_ && course_.closed && target_ == 0 && laps_done() >= course_.laps) {
      running_out_ = true;
      run_out_from_ = self.pos;
    }
    if (!loop_ && at_end) {
      finished_ = true;
      return {0.0, 0.0};
    }
    target_ = at_end ? 0 : (target_ + 1) % n;
  }
  const Vec2 d = course_.waypoints[target_] - self.pos;
  return {SteerToward(self.heading, std::atan2(d.y, d.x), sim), speed()};
}

double CourseAutopilot::speed() const {
  const size_t n = course_.waypoints.size();
  return course_.SpeedFrom((target_ + n - 1) % n);
}

std::unique_ptr<LeaderPilot> LeaderPlan::MakePilot() const {
  if (course) return std::make_unique<CourseAutopilot>(*course, loop);
  return std::make_unique<RandomAutopilot>(random);
}

}  // namespace shoal::sim
