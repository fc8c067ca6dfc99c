// Leader autopilots: what drives robot 0 when no operator does.
//  - RandomAutopilot: random speed and heading changes held for random times
//    (the dissertation's training leader, §3.5).
//  - CourseAutopilot: follows a waypoint course such as the two-lap test
//    rectangle of §5.6; courses are data (config/courses/).
#pragma once

#include <memory>

#include <optional>

#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/sim/world.h"

namespace shoal::sim {

struct RandomAutopilotParams {
  double min_speed_fraction = 0.2;  // of top speed
  double max_speed_fraction = 0.8;
  double min_hold = 0.5;  // s a choice is kept
  double max_hold = 2.0;
  double max_heading_change = M_PI / 2;  // rad per choice
  void Validate() const;
  bool operator==(const RandomAutopilotParams&) const = default;
};

struct Course {
  std::string name;
  std::vector<Vec2> waypoints;  // the leader starts at waypoints[0] heading to waypoints[1]
  bool closed = true;           // the last waypoint connects back to the first
  int laps = 2;
  double speed = 1.2;           // m/s
  double arrive_radius = 1.0;   // m; a waypoint is rounded when the leader is this close
  double run_out = 5.0;         // m driven toward the next waypoint after the last one
  // Per segment, by the waypoint it starts from: the leader's speed there;
  // empty, or 0 for a segment: `speed`. A long straight with speed changes is
  // the same line cut into segments of their own speeds.
  std::vector<double> segment_speed;
  bool crosses_itself = false;  // a figure-eight; otherwise a crossing is refused as a likely typo
  // Throws std::invalid_argument: fewer than two waypoints, a zero-length
  // segment, non-positive speed/radius, laps < 1, a segment speed < 0 or one
  // per waypoint missing, a crossing not declared.
  void Validate() const;
  // The leader's speed on the segment from waypoint i.
  double SpeedFrom(size_t i) const { return i < segment_speed.size() && segment_speed[i] > 0 ? segment_speed[i] : speed; }
  // Its speed when the course is done: the closed course's run-out is driven
  // toward waypoint 1, an open course ends on its last segment.
  double final_speed() const { return SpeedFrom(closed ? 0 : waypoints.size() - 2); }
  // Heading from waypoints[0] to waypoints[1].
  double start_heading() const;
  double lap_length() const;
};

class LeaderPilot {
 public:
  virtual ~LeaderPilot() = default;
  virtual Action Next(const RobotState& self, const SimParams& sim, Rng& rng) = 0;
  // True once a finite task (a course with laps) is complete.
  virtual bool finished() const { return false; }
};

class RandomAutopilot final : public LeaderPilot {
 public:
  // One leg of the path: hold a speed and steer toward a heading for `steps` steps.
  struct Leg {
    double heading = 0, speed = 0;
    int steps = 0;
  };
  explicit RandomAutopilot(const RandomAutopilotParams& p);
  // Inline: a GA steps one leader per test, every step.
  Action Next(const RobotState& self, const SimParams& sim, Rng& rng) override;
  // The next leg from `heading`: target speed, heading and hold, drawn in
  // that order. Next draws one when a leg ends; a caller that steers many
  // leaders side by side (common/train's vector lanes) draws them itself.
  static Leg DrawLeg(const RandomAutopilotParams& p, double heading, const SimParams& sim, Rng& rng);

 private:
  RandomAutopilotParams p_;
  Leg leg_;
};

class CourseAutopilot final : public LeaderPilot {
 public:
  // loop: ignore the lap count and drive the course until stopped.
  CourseAutopilot(const Course& course, bool loop);
  Action Next(const RobotState& self, const SimParams& sim, Rng& rng) override;
  bool finished() const override { return finished_; }
  int waypoints_rounded() const { return rounded_; }
  int laps_done() const;
  // The speed of the segment being driven.
  double speed() const;

 private:
  Course course_;
  bool loop_;
  size_t target_ = 1;
  int rounded_ = 0;
  bool running_out_ = false;
  Vec2 run_out_from_;
  bool finished_ = false;
};

// Turn toward `desired` heading, no more than the body allows this step.
inline double SteerToward(double heading, double desired, const SimParams& sim) {
  const double m = sim.max_turn_per_step();
  return Clamp(WrapAngle(desired - heading), -m, m);
}

inline Action RandomAutopilot::Next(const RobotState& self, const SimParams& sim, Rng& rng) {
  if (leg_.steps <= 0) leg_ = DrawLeg(p_, self.heading, sim, rng);
  --leg_.steps;
  return {SteerToward(self.heading, leg_.heading, sim), leg_.speed};
}

// Who drives the formation leader and from where it starts.
struct LeaderPlan {
  std::optional<Course> course;  // else the random autopilot
  RandomAutopilotParams random;
  bool loop = true;
  double start_heading = 0;
  Vec2 start{0, 0};
  std::unique_ptr<LeaderPilot> MakePilot() const;
};

}  // namespace shoal::sim
