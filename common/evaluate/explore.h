// Recording a recent memory with an explorer (§5.2, figs 5.1-5.3): one robot
// drives under an explorer (or any controller) around a sound source that
// stands still or drives the random autopilot, for T seconds; every tick's
// {L, I, R, A} is kept, with the simulator's ground-truth pose beside it for
// plots. How much of the time the robot spent in the information-rich zone
// (within info_radius of the source) is what separates the explorers.
#pragma once

#include <cstdint>
#include <vector>

#include "common/control/controller.h"
#include "common/memory/recent_memory.h"
#include "common/sim/autopilot.h"
#include "common/sim/world.h"

namespace shoal::evaluate {

struct ExploreParams {
  sim::SimParams sim;
  double seconds = 100;
  bool moving_source = false;
  sim::RandomAutopilotParams source_pilot;
  double start_distance = 3;  // m; at a bearing and heading drawn from the seed
  double info_radius = 3;     // m
  uint64_t seed = 1;
  void Validate() const;
};

struct ExploreResult {
  std::vector<memory::SensorActionPair> pairs;
  std::vector<sim::Vec2> source_path;  // one per pair
  double in_zone_fraction = 0;
  double mean_distance = 0, max_distance = 0, final_distance = 0;
};

ExploreResult Explore(const ExploreParams& params, control::Controller& explorer);

}  // namespace shoal::evaluate
