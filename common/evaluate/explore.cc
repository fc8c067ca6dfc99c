#include "common/evaluate/explore.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/control/explorers.h"
#include "common/base/rng.h"
#include "common/memory/recent_memory.h"

namespace shoal::evaluate {

const char* SourceMotionName(SourceMotion m) {
  switch (m) {
    case SourceMotion::kStationary: return "stationary";
    case SourceMotion::kMoving: return "moving";
    case SourceMotion::kPassing: return "passing";
  }
  return "?";
}

void PassingParams::Validate(const sim::SimParams& s) const {
  SHOAL_THROW_UNLESS(half_length > 0, "half_length_m: expected > 0");
  SHOAL_THROW_UNLESS(max_offset >= 0 && max_offset < half_length, "max_offset_m: expected 0 <= offset < half_length_m");
  SHOAL_THROW_UNLESS(min_speed > 0 && min_speed <= max_speed, "min_speed_mps = " + std::to_string(min_speed) +
                                                                 ": expected 0 < min_speed_mps <= max_speed_mps (" +
                                                                 std::to_string(max_speed) + ")");
  SHOAL_THROW_UNLESS(max_speed <= s.top_speed, "max_speed_mps = " + std::to_string(max_speed) +
                                                   ": expected <= top_speed_mps (" + std::to_string(s.top_speed) + ")");
}

void ExploreParams::Validate() const {
  sim.Validate();
  source_pilot.Validate();
  passing.Validate(sim);
  // A recent memory: an hour at 50 Hz is 180 000 pairs, where the learners take minutes.
  SHOAL_THROW_UNLESS(std::isfinite(seconds) && seconds > 0 && seconds <= 3600,
                     "seconds = " + std::to_string(seconds) + ": expected 0 < seconds <= 3600 (an hour)");
  SHOAL_THROW_UNLESS(start_distance > 0, "start_distance_m: expected > 0");
  SHOAL_THROW_UNLESS(info_radius > 0, "info_radius_m: expected > 0");
}

ExploreResult Explore(const ExploreParams& p, control::Controller& explorer) {
  p.Validate();
  explorer.Reset();
  Rng place = Rng::Derive(p.seed, 0x706c6163ULL);  // "plac"
  Rng pilot_rng = Rng::Derive(p.seed, 0x70696c6fULL);
  Rng ear_rng = Rng::Derive(p.seed, 0x65617273ULL);
  std::vector<sim::RobotState> start(2);
  const double bearing = place.Uniform(-M_PI, M_PI);
  start[1].pos = p.start_distance * sim::Vec2{std::cos(bearing), std::sin(bearing)};
  start[1].heading = place.Uniform(-M_PI, M_PI);
  sim::World world(p.sim, start);
  sim::RandomAutopilot pilot(p.source_pilot);
  const bool noisy = p.sim.sensor_noise > 0;
  const auto steps = static_cast<uint64_t>(std::llround(p.seconds / p.sim.dt));
  const double straight_band = 1e-12;

  ExploreResult out;
  out.pairs.reserve(steps);
  out.source_path.reserve(steps);
  uint64_t in_zone = 0;
  double sum = 0;
  std::vector<sim::Action> acts(2);
  const bool passing = p.source == SourceMotion::kPassing;
  uint64_t pass_ticks_left = 0;
  double pass_speed = 0;
  for (uint64_t k = 0; k < steps; ++k) {
    if (passing && pass_ticks_left == 0) {
      // A new pass; the robot never moves, so it is always aimed at.
      const double bearing = pilot_rng.Uniform(-M_PI, M_PI);
      const double offset = pilot_rng.Uniform(-p.passing.max_offset, p.passing.max_offset);
      pass_speed = pilot_rng.Uniform(p.passing.min_speed, p.passing.max_speed);
      const sim::Vec2 toward{-std::cos(bearing), -std::sin(bearing)}, side{-toward.y, toward.x};
      sim::RobotState source;
      source.pos = world.robot(1).pos + (-p.passing.half_length) * toward + offset * side;
      source.heading = std::atan2(toward.y, toward.x);
      world.set_robot(0, source);
      pass_ticks_left = std::max<uint64_t>(1, std::llround(2 * p.passing.half_length / pass_speed / p.sim.dt));
    }
    const sim::SensorReading heard = world.Hear(1, 0, noisy ? &ear_rng : nullptr);
    acts[0] = p.source == SourceMotion::kMoving ? pilot.Next(world.robot(0), p.sim, pilot_rng)
              : passing                         ? sim::Action{0, pass_speed}
                                                : sim::Action{0, 0};
    acts[1] = explorer.Act(heard);
    if (passing) {
      acts[1].speed = 0;  // as in the ambiguity test: it turns but cannot move
      --pass_ticks_left;
    }
    const sim::RobotState& self = world.robot(1);
    memory::SensorActionPair pair{.left = heard.left,
                                  .intensity = 0.5 * (heard.left + heard.right),
                                  .right = heard.right,
                                  .action = memory::DiscreteAction(acts[1].turn, straight_band),
                                  .turn = acts[1].turn,
                                  .speed = acts[1].speed,
                                  .tick = k,
                                  .time = world.time(),
                                  .has_pose = true,
                                  .x = self.pos.x,
                                  .y = self.pos.y,
                                  .heading = self.heading};
    out.pairs.push_back(pair);
    out.source_path.push_back(world.robot(0).pos);
    const double d = sim::Distance(self.pos, world.robot(0).pos);
    if (d <= p.info_radius) ++in_zone;
    sum += d;
    out.max_distance = std::max(out.max_distance, d);
    world.Step(acts);
  }
  out.in_zone_fraction = steps ? static_cast<double>(in_zone) / static_cast<double>(steps) : 0;
  out.mean_distance = steps ? sum / static_cast<double>(steps) : 0;
  out.final_distance = sim::Distance(world.robot(1).pos, world.robot(0).pos);
  return out;
}

std::vector<memory::SensorActionPair> PurposefulMemory(double seconds, uint64_t explorer_seed) {
  ExploreParams ep;
  ep.sim.collisions = false;
  ep.seconds = seconds;
  control::PurposefulRandomExplorer explorer({}, control::BodyLimits::From(ep.sim), Rng(explorer_seed));
  return Explore(ep, explorer).pairs;
}

}  // namespace shoal::evaluate
