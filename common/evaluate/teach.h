// Onboard estimation, the human in the loop (§4.2.3): the robot stands
// still while a teacher moves the sound source to places in one sector at a
// time — left of the robot, in front, right — saying which sector it is in.
// Each reading is kept with the sector as its action (source left: turn
// left), so the labelled samples are a memory like any other and the same
// tools read, mirror and learn from them. The front sector's width is the
// teacher's; the network's on-center zone comes from the samples (§4.2.3:
// "the training process determines the size of the on-center zone").
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/memory/recent_memory.h"
#include "common/sim/world.h"

namespace shoal::evaluate {

struct TeachParams {
  sim::SimParams sim;
  int positions = 40;        // source positions per sector
  int samples = 5;           // readings at each position (the listener's noise differs)
  double front_deg = 15;     // half-width of the front sector
  double min_distance = 0.5, max_distance = 5;  // m
  uint64_t seed = 1;
  void Validate() const;
};

struct TeachResult {
  std::vector<memory::SensorActionPair> pairs;  // tick after tick, sector by sector
  std::vector<sim::Vec2> source_path;           // one per pair
  std::array<size_t, 3> per_sector{};           // left, front, right
};

TeachResult Teach(const TeachParams& params);

}  // namespace shoal::evaluate
