#include "common/evaluate/ambiguity.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/base/rng.h"

namespace shoal::evaluate {

void AmbiguityParams::Validate() const {
  sim.Validate();
  SHOAL_THROW_UNLESS(!speeds.empty(), "speed_mps: expected at least one source speed");
  for (double s : speeds)
    SHOAL_THROW_UNLESS(s > 0 && s <= sim.top_speed, "speed_mps = " + std::to_string(s) +
                                                        ": expected 0 < speed <= top_speed_mps");
  SHOAL_THROW_UNLESS(start_distance > 0, "start_distance_m: expected > 0");
  SHOAL_THROW_UNLESS(run_past > 0, "run_past_m: expected > 0");
  SHOAL_THROW_UNLESS(follow_deg > 0 && follow_deg < 90, "follow_deg: expected 0 < deg < 90");
  SHOAL_THROW_UNLESS(symmetric_deg > 0 && symmetric_deg < 45, "symmetric_deg: expected 0 < deg < 45");
  SHOAL_THROW_UNLESS(symmetric_m > 0, "symmetric_m: expected > 0");
  SHOAL_THROW_UNLESS(warm_up >= 0, "warm_up_s: expected >= 0");
  // The robot must be free to turn before the last symmetric_m, or being held
  // would make every pass symmetric.
  const double free_from = EarLine(sim) + symmetric_m;
  SHOAL_THROW_UNLESS(start_distance > free_from,
                     "start_distance_m = " + std::to_string(start_distance) + ": expected > " + std::to_string(free_from) +
                         " (the ears' line " + std::to_string(EarLine(sim)) + " m ahead, plus symmetric_m)");
  for (double s : speeds) {
    const double held_m = static_cast<double>(WarmUpSteps(*this)) * sim.dt * s;
    SHOAL_THROW_UNLESS(held_m <= start_distance - free_from,
                       "warm_up_s = " + std::to_string(warm_up) + ": expected <= " +
                           std::to_string((start_distance - free_from) / s) + " s at speed_mps " + std::to_string(s) +
                           " (the robot is held while the source drives " + std::to_string(held_m) + " m of the " +
                           std::to_string(start_distance - free_from) + " m before its last symmetric_m)");
  }
}

double EarLine(const sim::SimParams& sim) { return sim.sensor_offset * std::cos(sim.sensor_angle); }
uint64_t WarmUpSteps(const AmbiguityParams& p) { return static_cast<uint64_t>(std::llround(p.warm_up / p.sim.dt)); }

AmbiguityRun RunAmbiguityOnce(const AmbiguityParams& p0, double speed, control::Controller& c) {
  p0.Validate();
  AmbiguityParams p = p0;
  p.sim.collisions = false;  // the source passes through the robot's middle
  c.Reset();
  std::vector<sim::RobotState> start(2);
  start[0].pos = {p.start_distance, 0};
  start[0].heading = M_PI;  // straight at the robot
  start[1].pos = {0, 0};
  start[1].heading = 0;
  sim::World world(p.sim, start);
  Rng ear_rng = Rng::Derive(p.seed, 0x65617273ULL);
  const bool noisy = p.sim.sensor_noise > 0;
  AmbiguityRun r;
  r.speed = speed;
  // The source passes between the ears where they stand, ahead of the
  // robot's centre: from there on both ears hear it fall.
  const double ear_line = EarLine(p.sim);
  r.pass_time = (p.start_distance - ear_line) / speed;
  const uint64_t warm_up_steps = WarmUpSteps(p);
  const auto steps = static_cast<uint64_t>(std::llround((p.start_distance + p.run_past) / speed / p.sim.dt));
  std::vector<sim::Action> acts(2);
  bool passed = false;
  double facing = 0, facing_since = -1;
  for (uint64_t k = 0; k < steps; ++k) {
    acts[0] = {0, speed};
    const sim::Action a = c.Act(world.Hear(1, 0, noisy ? &ear_rng : nullptr));
    acts[1] = {k < warm_up_steps ? 0.0 : a.turn, 0.0};  // it can turn but not move
    world.Step(acts);
    const sim::Vec2 to = world.robot(0).pos - world.robot(1).pos;
    facing = std::abs(sim::WrapAngle(std::atan2(to.y, to.x) - world.robot(1).heading)) * 180 / M_PI;
    if (!passed) {
      passed = world.robot(0).pos.x < ear_line;
      // The tick the source crosses counts as before the pass in both: its
      // turn was decided on what the ears heard before the crossing.
      const double off_deg = std::abs(sim::WrapAngle(world.robot(1).heading)) * 180 / M_PI;
      if (world.robot(0).pos.x < ear_line + p.symmetric_m) r.approach_off_deg = std::max(r.approach_off_deg, off_deg);
      r.turned_before_pass_deg = std::max(r.turned_before_pass_deg, off_deg);
      if (passed) r.symmetric = r.approach_off_deg <= p.symmetric_deg;
    } else if (facing < p.follow_deg) {
      if (facing_since < 0) facing_since = world.time();
    } else {
      facing_since = -1;  // a search sweeping past the source is not following it
    }
  }
  r.final_bearing_deg = facing;
  r.followed = facing_since >= 0;
  r.follow_delay = r.followed ? facing_since - r.pass_time : -1;
  return r;
}

}  // namespace shoal::evaluate
