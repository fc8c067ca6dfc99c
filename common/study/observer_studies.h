// The graph observer's experiments (chapter 7.1), as protocols over seeds:
// what `shoal observe --study` runs and renders.
//  - detection: the observer's surprise rule against the deliberator's goal
//    rule on a changing environment, both set on seeds of their own to the
//    same false-alarm budget;
//  - traps: a source straight behind, classic logic alone and with its
//    observer;
//  - wall: a reflecting wall's echo drawing classic logic toward it, alone
//    and with its observer (the acoustic rendering mode);
//  - postulates: a follower driven by its graph alone, from memories with
//    parts missing, with and without postulated situations.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/evaluate/evaluate.h"
#include "common/learn/cluster_graph.h"
#include "common/memory/recent_memory.h"
#include "common/observer/observe.h"

namespace shoal::study {

// ---------------------------------------------------------------- detection

struct DetectionStudyParams {
  uint64_t first_seed = 1;       // scored seeds first_seed .. first_seed + seeds - 1
  int seeds = 10;
  int calibration_seeds = 20;    // from first_seed + 1000, never scored
  int false_alarms = 0;          // each rule may raise this many over the calibration seeds
  bool calibrate_goal = true;    // else the goal rule keeps its own low_fraction
  std::optional<double> threshold;  // the surprise threshold given instead of calibrated
  void Validate() const;
};

struct DetectionStudy {
  uint64_t calibration_first = 0;
  double default_low_fraction = 0, low_fraction = 0;  // the goal rule's, before and after calibration
  double threshold = 0;
  int calibration_goal_alarms = 0, calibration_surprise_alarms = 0;
  // The scored seeds, in order, each without and with the fault.
  std::vector<observer::DetectionRun> quiet, faulty;
  int surprise_first = 0, goal_first = 0;  // seeds on which that rule alarmed first after the fault
  std::vector<double> leads;               // goal delay - surprise delay, on seeds where both alarmed
  int quiet_goal_alarms = 0, quiet_surprise_alarms = 0;  // false alarms without the fault
  double window_s = 0;                     // the counted window of one run
};

DetectionStudy RunDetectionStudy(observer::DetectionParams p, const sim::LeaderPlan& plan,
                                 const std::function<formation::ControllerFactory(uint64_t)>& factory,
                                 const DetectionStudyParams& sp);

// ---------------------------------------------------------------- traps

struct ObserverStudyParams {
  learn::ClusterGraphParams graph = observer::DefaultGraphParams();
  observer::ObserverParams observer;
  uint64_t first_seed = 1;
  int seeds = 10;
  // One memory every seed's observer is built from (named in errors as
  // `memory_name`); none: each seed's own.
  std::optional<std::vector<memory::SensorActionPair>> memory;
  std::string memory_name;
};

struct TrapSeed {
  uint64_t seed = 0;
  size_t clusters = 0;
  observer::TrapRun greedy, guided;  // classic logic alone, and with its observer
};

struct TrapStudy {
  std::vector<TrapSeed> runs;
  int greedy_escaped = 0, guided_escaped = 0;
  std::vector<double> guided_times_s;  // of the guided runs that escaped
};

// Each seed's observer is built from that seed's purposeful memory of 100 s
// unless a memory is given. Throws std::invalid_argument naming the memory
// when no observer can be built from it.
TrapStudy RunTrapStudy(const observer::TrapParams& tp, const ObserverStudyParams& sp);

// ---------------------------------------------------------------- wall

// A leader driving straight 1 m beside a wall that reflects 0.8 of the
// sound; the follower runs classic logic. Reached: it got to the wall's line.
struct WallRun {
  double max_y = 0, final_distance = 0;
  bool crossed = false;
  observer::ObserverCounts counts;
  uint64_t drove = 0;  // ticks the observer's escape drove
};

// `obs` null: classic logic alone. `pairs`: what the follower heard and did.
WallRun RunWall(bool wall, uint64_t seed, observer::GraphObserver* obs, bool escape,
                std::vector<memory::SensorActionPair>* pairs);

struct WallSeed {
  uint64_t seed = 0;
  WallRun open, greedy;          // without the wall, and by it alone
  std::optional<WallRun> guided; // by it with the observer; none when no graph came of the memory
  std::string no_graph;          // why not
};

struct WallStudy {
  std::vector<WallSeed> runs;
  int greedy_reached = 0, guided_reached = 0;
};

// Each seed's observer is built from the same follower's drive in the open
// (after its first 100 pairs) unless a memory is given, whose failure to
// give a graph throws std::invalid_argument naming it.
WallStudy RunWallStudy(const ObserverStudyParams& sp);

// ---------------------------------------------------------------- postulates

struct PostulateRow {
  std::string memory;  // "whole", "no right turns", "never near (louder half dropped)"
  bool postulates = false;
  int held = 0, no_graph = 0;  // held: completed with no leader lost
  std::vector<double> mean_distance, turn_reversals_per_min, ticks_on_postulated;  // per seed with a graph
};

// From each seed's purposeful memory of 100 s, cut three ways, each with and
// without postulates (the observer's own setting of them is overridden).
std::vector<PostulateRow> RunPostulateStudy(const evaluate::EvaluationParams& ep, const ObserverStudyParams& sp);

}  // namespace shoal::study
