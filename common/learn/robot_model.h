// The farm's simulated model of one robot (Parker's punctuated anytime
// learning: the model the GA runs on is biased toward the robot it serves),
// fitted to what the robot itself recorded. The robot reports readings, not
// poses, so the fit uses what a follower's memory says on its own:
//  - ear gains: a follower keeps its leader ahead on average, so over a
//    memory the median of log(L / R) is the log of the ears' gain ratio
//    (0 for matched ears). The louder ear keeps gain 1: intensities are
//    relative to the world's, and a fault lowers an ear.
//  - ear noise: multiplicative noise shows as tick-to-tick jitter of
//    log(L / R) beyond what the motion explains; the median absolute
//    second difference of log(L / R) estimates it (the motion is smooth at
//    50 Hz, the noise is not).
//  - speed: not fitted. A follower asks for less than its top speed most of
//    the time, so its memory does not show the body's limit; the prior's is kept.
// Fit from a memory of a few hundred pairs at least; fewer keep the prior.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "common/memory/recent_memory.h"

namespace shoal::learn {

struct RobotModel {
  double left_gain = 1.0, right_gain = 1.0;
  double sensor_noise = 0.0;  // relative s.d. per ear
  double top_speed = 1.8;     // m/s
  uint64_t pairs = 0;         // the fit used this many pairs (0: the prior)
  std::string Text() const;   // "left 0.52 right 1 noise 0.01 speed 1.2 (1200 pairs)"
  bool operator==(const RobotModel&) const = default;
};

inline constexpr size_t kMinFitPairs = 200;

// `prior` for what the memory cannot tell (fewer than kMinFitPairs usable pairs).
RobotModel FitRobotModel(std::span<const memory::SensorActionPair> pairs, const RobotModel& prior = {});

}  // namespace shoal::learn
