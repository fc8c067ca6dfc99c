// Recording a recent memory with an explorer (§5.2, figs 5.1-5.3): one robot
// drives under an explorer (or any controller) around a sound source that
// stands still or drives the random autopilot, for T seconds; or, to give a
// memory of the front/back ambiguity's situation (§5.6), the robot may only
// turn while the source drives straight past it, again and again, from
// random bearings at random speeds. Every tick's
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

enum class SourceMotion { kStationary, kMoving, kPassing };
const char* SourceMotionName(SourceMotion m);  // "stationary", "moving", "passing"

// Each pass starts half_length before the robot at a random bearing, aimed
// at a point up to max_offset to the side of it, and ends half_length past.
struct PassingParams {
  double half_length = 5;    // m
  double max_offset = 0.3;   // m
  double min_speed = 0.2;    // m/s (the ambiguity test's slow source)
  double max_speed = 1.5;    // m/s (its fast one)
  void Validate(const sim::SimParams& sim) const;
  bool operator==(const PassingParams&) const = default;
};

struct ExploreParams {
  sim::SimParams sim;
  double seconds = 100;
  SourceMotion source = SourceMotion::kStationary;
  sim::RandomAutopilotParams source_pilot;  // kMoving
  PassingParams passing;                    // kPassing
  double start_distance = 3;  // m; at a bearing and heading drawn from the seed
  double info_radius = 3;     // m
  uint64_t seed = 1;
  void Validate() const;
  bool operator==(const ExploreParams&) const = default;
};

struct ExploreResult {
  std::vector<memory::SensorActionPair> pairs;
  std::vector<sim::Vec2> source_path;  // one per pair
  double in_zone_fraction = 0;
  double mean_distance = 0, max_distance = 0, final_distance = 0;
};

ExploreResult Explore(const ExploreParams& params, control::Controller& explorer);

// `seconds` of the purposeful-but-random explorer (default settings, its
// choices drawn from Rng(explorer_seed)) around a stationary source, at the
// default world without collisions: the memory tests and benchmarks learn from.
std::vector<memory::SensorActionPair> PurposefulMemory(double seconds, uint64_t explorer_seed = 1);

}  // namespace shoal::evaluate
