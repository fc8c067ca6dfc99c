// The changing-environment experiment made small, for tests of the
// detection runs and of the study over them: a line of three behind the
// random autopilot, robot 2's left ear dropping to a fifth of its gain at
// 110 s, followers on classic logic (no network file needed).
#pragma once

#include <memory>

#include "common/control/classic_logic.h"
#include "common/observer/observe.h"

namespace shoal::observer::fixtures {

inline DetectionParams SmallLine() {
  DetectionParams p;
  p.formation.robots = 3;
  p.formation.duration = 150;
  formation::WorldEvent fouled;
  fouled.at_s = 110;
  fouled.robot = 2;
  fouled.left_gain = 0.2;
  p.formation.events.push_back(fouled);
  p.robot = 2;
  p.memory_from_s = 10;
  p.build_at_s = 100;
  return p;
}

inline formation::ControllerFactory Classic(const sim::SimParams& sim) {
  return [sim](int) -> std::unique_ptr<control::Controller> {
    return std::make_unique<control::ClassicLogicController>(control::ClassicLogicParams{}, control::BodyLimits::From(sim));
  };
}

}  // namespace shoal::observer::fixtures
