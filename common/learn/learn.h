// Learning a controller from a recent memory (the dissertation's chapters 5-6):
// a learner turns the memory into a training set, and the elite GA of §3.4
// grows a winner-take-all network (left / straight / right) that scores well
// on it. No candidate is ever tried on the robot: that is the point.
//
// A training set is one format for every learner: examples of a window of
// readings (raw L, R[, I], oldest first) and the action wanted there — or, for
// a negative example, an action *not* wanted. The network's input transform
// (relative, §4.3) is applied to the windows once, the same function the
// controller applies in use.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/base/parallel.h"
#include "common/ga/elite_ga.h"
#include "common/memory/recent_memory.h"
#include "common/nn/network.h"

namespace shoal::learn {

struct TrainingExample {
  std::vector<double> window;  // history * reading_size raw values, oldest reading first
  int8_t action = 0;           // -1 left, 0 straight, +1 right
  bool negative = false;       // the action taken made things worse: reward any other
  std::string set;             // where it came from: "positive", "RC_left", "DC_straight->left", ...
  bool mirrored = false;
  // Sensor prediction: no right action, a reward per action (left, straight,
  // right) instead; set when `rewarded`.
  bool rewarded = false;
  std::array<double, 3> reward{};
};

struct TrainingSet {
  int history = 1;
  int reading_size = 2;  // 2: L, R; 3: L, R, I
  std::vector<TrainingExample> examples;
  // Examples per wanted action (left, straight, right), positives only.
  std::array<size_t, 3> per_action() const;
  size_t negatives() const;
};

enum class Fitness {
  kFraction,        // share of all examples answered right (§5.3)
  kPercentPerClass, // mean over actions of the share right for that action (§5.5.1)
  kReward           // rewarded examples: reward earned, 0 = the worst choice everywhere, 1 = the best (§6.2)
};

struct GrowParams {
  ga::EliteGaParams ga;  // minimize is ignored: fitness is a score
  int hidden = 4;
  Fitness fitness = Fitness::kPercentPerClass;
  nn::InputTransform transform = nn::InputTransform::kRelative;
  // Per-class fitness: (1 - class_balance) x the mean over classes +
  // class_balance x the worst class. A network that never turns one way
  // gets its mirror class right for the per-class mean's sake and scores
  // 62 % where a balanced one scores 74 %: the GA settles there as often as
  // not. The worst class counted makes that a poor place to settle. 0: the
  // dissertation's mean.
  double class_balance = 0;
  // Independent GA runs (seeds ga.seed, then derived ones); the network of
  // the best score is kept. 1: one run.
  int restarts = 1;
  void Validate() const;
};

struct GrowResult {
  nn::Network network;
  ga::GaResult ga;                   // with restarts: the kept run's
  double score = 0;                  // of the returned network on the whole set, 0..1
  std::array<double, 3> per_action{};  // share right per action (NaN: no examples)
  double negatives = 0;                // share of negative examples answered with another action (NaN: none)
};

// Throws std::invalid_argument if the set is empty or inconsistent.
GrowResult GrowNetwork(const TrainingSet& set, const GrowParams& p, ThreadPool& pool,
                       const ga::ProgressFn& progress = {});

// Appends every example's mirror image (§5.4): ears swapped in each reading,
// the action turned the other way, the reward too. Returns how many.
size_t AppendMirrors(TrainingSet& set);

// The training set as CSV, one example per row: set,action,negative,mirrored,v0,v1,...
std::string TrainingSetCsv(const TrainingSet& set);

// Every learner's warnings about what its memory lacks (the dissertation's
// assumption 3: the memory must hold a complete strategy): actions the memory
// never took, when it is given, and then actions the training set has no
// example of. Both are needed: a set can name an action the memory never took
// (sensor prediction's codebook predicts outcomes for every action), and a
// memory can take one that no usable stretch of it keeps. With mirroring one
// missing side is made up for and not warned of; missing turns are not.
// Onboard estimation passes no memory: its actions are a teacher's sector
// labels, and each sample is an example, so the set says it all.
std::vector<std::string> Completeness(const TrainingSet& set, bool mirrored,
                                      std::span<const memory::SensorActionPair> memory);

}  // namespace shoal::learn
