// What a robot's ears report, as a choice of the scenario: the world's
// analytic inverse-square model (World::Hear, the fast default), or a model
// that renders the sound itself and listens to it (common/acoustics). A
// formation asks the model once per tick to take in the world, then asks it
// what each follower hears of each source.
#pragma once

#include <functional>
#include <memory>

#include "common/sim/world.h"

namespace shoal::sim {

class SensorModel {
 public:
  virtual ~SensorModel() = default;
  // The world as it is at the start of a tick, before any Hear.
  virtual void Listen(const World& world) = 0;
  virtual SensorReading Hear(const World& world, int listener, int source, Rng* rng) = 0;
};

// Makes a model for a world of `robots` robots in which robot i follows
// leader_of[i] (-1: nobody).
using SensorModelFactory = std::function<std::unique_ptr<SensorModel>(const std::vector<int>& leader_of)>;

}  // namespace shoal::sim
