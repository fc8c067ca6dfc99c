#include "common/evaluate/explore.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/base/rng.h"
#include "common/memory/recent_memory.h"

namespace shoal::evaluate {

void ExploreParams::Validate() const {
  sim.Validate();
  source_pilot.Validate();
  SHOAL_THROW_UNLESS(std::isfinite(seconds) && seconds > 0, "seconds: expected > 0");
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
  for (uint64_t k = 0; k < steps; ++k) {
    const sim::SensorReading heard = world.Hear(1, 0, noisy ? &ear_rng : nullptr);
    acts[0] = p.moving_source ? pilot.Next(world.robot(0), p.sim, pilot_rng) : sim::Action{0, 0};
    acts[1] = explorer.Act(heard);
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

}  // namespace shoal::evaluate
