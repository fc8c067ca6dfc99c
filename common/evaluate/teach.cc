#include "common/evaluate/teach.h"

#include <cmath>
#include <string>

#include "common/base/check.h"
#include "common/base/rng.h"

namespace shoal::evaluate {

void TeachParams::Validate() const {
  sim.Validate();
  SHOAL_THROW_UNLESS(positions >= 1, "positions = " + std::to_string(positions) + ": expected >= 1 per sector");
  SHOAL_THROW_UNLESS(samples >= 1, "samples = " + std::to_string(samples) + ": expected >= 1 per position");
  SHOAL_THROW_UNLESS(front_deg > 0 && front_deg < 90, "front_deg = " + std::to_string(front_deg) + ": expected 0 < front_deg < 90");
  SHOAL_THROW_UNLESS(min_distance > 0 && max_distance > min_distance,
                     "distances " + std::to_string(min_distance) + ".." + std::to_string(max_distance) +
                         ": expected 0 < min < max");
}

TeachResult Teach(const TeachParams& p) {
  p.Validate();
  Rng place = Rng::Derive(p.seed, 0x74656163ULL);  // "teac"
  Rng ear_rng = Rng::Derive(p.seed, 0x65617273ULL);
  std::vector<sim::RobotState> start(2);
  start[1].heading = place.Uniform(-M_PI, M_PI);
  start[0].pos = {100, 100};
  sim::World world(p.sim, start);
  const bool noisy = p.sim.sensor_noise > 0;
  const double front = p.front_deg * M_PI / 180;
  TeachResult out;
  uint64_t tick = 0;
  // Sectors in the dissertation's order of actions: left, front, right. Behind the
  // robot counts as left or right: the robot has only these three answers.
  for (int sector = -1; sector <= 1; ++sector) {
    for (int k = 0; k < p.positions; ++k) {
      double bearing = 0;  // from the robot's heading, > 0 to its left
      if (sector == 0) bearing = place.Uniform(-front, front);
      else bearing = -sector * place.Uniform(front, M_PI);
      // Uniform over the sector's area, not its radius: a teacher walks about it.
      const double r2 = place.Uniform(p.min_distance * p.min_distance, p.max_distance * p.max_distance);
      const double d = std::sqrt(r2), a = start[1].heading + bearing;
      sim::RobotState source;
      source.pos = start[1].pos + d * sim::Vec2{std::cos(a), std::sin(a)};
      world.set_robot(0, source);
      for (int s = 0; s < p.samples; ++s, ++tick) {
        const sim::SensorReading heard = world.Hear(1, 0, noisy ? &ear_rng : nullptr);
        out.pairs.push_back({.left = heard.left,
                             .intensity = 0.5 * (heard.left + heard.right),
                             .right = heard.right,
                             .action = static_cast<int8_t>(sector),
                             .tick = tick,
                             .time = static_cast<double>(tick) * p.sim.dt,
                             .has_pose = true,
                             .x = start[1].pos.x,
                             .y = start[1].pos.y,
                             .heading = start[1].heading});
        out.source_path.push_back(source.pos);
        ++out.per_sector[static_cast<size_t>(sector + 1)];
      }
    }
  }
  return out;
}

}  // namespace shoal::evaluate
