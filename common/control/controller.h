// The control layer of the robot's three-layer architecture
// (services/README.md): one interface for everything that turns what a robot
// hears into what it does.
// A controller may keep internal state (an input window, timers); Reset()
// forgets it. Controllers are not thread-safe; use one per robot.
#pragma once

#include <memory>
#include <string>

#include "common/sim/world.h"

namespace shoal::control {

class Controller {
 public:
  virtual ~Controller() = default;
  // `reading` is the leader's sound at the two ears, in the world's units.
  virtual sim::Action Act(const sim::SensorReading& reading) = 0;
  virtual void Reset() {}
  virtual std::string name() const = 0;
};

// How a body's limits map controller outputs to an action.
struct BodyLimits {
  double top_speed = 1.8;          // m/s
  double max_turn_per_step = 0.0;  // rad
  static BodyLimits From(const sim::SimParams& p) { return {p.top_speed, p.max_turn_per_step()}; }
};

}  // namespace shoal::control
