// The memory learners by name with the seed's parameters, for tools that
// run them all side by side (shoal study, shoal bench learn).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "common/learn/learn.h"
#include "common/memory/recent_memory.h"

namespace shoal::learn {

// reactive, principle-parts, sensor-prediction, cluster-graph: the learners
// that need nothing but a recent memory.
const std::vector<std::string>& MemoryLearners();

// The training set `name` makes of the memory, and the fitness the GA grows
// it with. Throws std::invalid_argument for an unknown name, and as the
// learner does for a memory it cannot use.
TrainingSet DefaultSet(const std::string& name, std::span<const memory::SensorActionPair> memory, Fitness* fitness);

// The GA each learner is grown with by default: population 30, stopping
// after 50 generations without a better network, 200 at most — except sensor
// prediction, whose fitness is flat (a network scores by summed predicted
// gains over a few hundred elements, and early GA stalls leave lopsided
// networks), and whose set is small enough to afford population 60 and 100
// generations of patience.
GrowParams DefaultGrow(const std::string& name);

}  // namespace shoal::learn
